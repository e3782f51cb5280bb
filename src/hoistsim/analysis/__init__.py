"""What hoistsim computes from the solvers: the simulate driver, natural frequencies,
energy, stability, summaries, and the registry of output variables."""
