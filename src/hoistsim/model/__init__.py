"""The physics a user describes: the hoist, its motion, the excitation, the initial state,
and what follows from them alone (the kinematics on a grid, the frozen spectrum, the true
modes).  Nothing here knows of a solver or an integrator."""
