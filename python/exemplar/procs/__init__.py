"""Processes of a run: starting and stopping them (process.stop_process, the one
way), and private network namespaces for LCM on loopback (netns)."""
