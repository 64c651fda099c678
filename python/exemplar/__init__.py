"""Exemplar's Python tools: plots of the planner's contact regions and parameter sweeps."""
