"""Every plot of Exemplar: the planner report (regions, forces, joints), the sweeps, planned vs
measured, and the Fig 10 filmstrip; common holds what they share."""
