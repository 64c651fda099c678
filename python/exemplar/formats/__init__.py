"""Data formats shared by the host tools (plan upload ids, ...)."""
