"""Dynamic identification: standard and base parameters, excitation trajectories, estimation, physical consistency."""
