"""Time integrators: they know nothing of ropes, only of ``M q̈ + C q̇ + K q = F``.

``collocation``: error-controlled collocation Runge–Kutta (Radau IIA by default), the
``auto`` of ``[solver] integrator``; ``newmark``: fixed-step Newmark-β.  How a solver uses
them is :mod:`hoistsim.solvers.stepping`.
"""

#: the integrator choices of a case file's [solver] table -> what each is
INTEGRATORS = {
    "auto": "error-controlled Radau IIA collocation, dt is the output interval (default)",
    "newmark": "fixed-step Newmark-beta, dt is the step (the paper's)",
}
