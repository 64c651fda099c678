"""Exemplar's host runtime, by role: formats (plan table, firmware codes, URDF,
demonstration, rotations), run (the one closed-loop sequence and its LCM and
CAN links, perception, success, trials, bench), plots (every plot and the
filmstrip), canbus (the CAN tools), procs (network namespaces, processes)."""
