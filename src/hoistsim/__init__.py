"""hoistsim: lateral dynamics of cable-guided hoisting systems with time-varying length.

SI units throughout: [m], [s], [kg], [N], [rad/s].  The package is layered, each layer
importing only those below it:

``hoistsim.app``       case files, the CLI, plots, reports, sweeps, atomic output files
``hoistsim.analysis``  simulate (the driver), frequencies, energy, stability, summaries
``hoistsim.solvers``   the solver plug-ins (modal, direct) and the time integrators
``hoistsim.model``     the physics a user describes: hoist, motion, excitation, modes

The public API is this package's face:

>>> import hoistsim as hs
>>> case = hs.load_case("examples/paper.toml")          # doctest: +SKIP
>>> hs.natural_frequencies(case.hoist, [100.0], 6)      # doctest: +SKIP
>>> res = hs.simulate(case); res.energy.energy          # doctest: +SKIP

Names are imported on first use, so that ``hoistsim --help`` starts quickly.
"""

from __future__ import annotations

import importlib

from ._version import __version__
from .errors import CaseFileError, EnvironmentFault, HoistsimError, ParameterError, SolverError

#: public name -> module that defines it
_PUBLIC = {
    "Case": "analysis.case", "OutputSettings": "analysis.case",
    "load_case": "app.casefile", "case_from_dict": "app.casefile",
    "NoExcitation": "model.excitation", "Sines": "model.excitation",
    "TableExcitation": "model.excitation", "sine": "model.excitation",
    "FREQUENCY_METHODS": "analysis.frequencies", "Crossing": "analysis.resonance",
    "FrequencyHistory": "analysis.resonance", "frequencies_along": "analysis.resonance",
    "natural_frequencies": "analysis.frequencies", "resonance_crossings": "analysis.resonance",
    "harmonic_response": "analysis.frequencies",
    "Hoist": "model.hoist", "InitialState": "model.initial", "Kinematics": "model.kinematics",
    "MotionState": "model.motion", "TableProfile": "model.motion", "s_curve": "model.profiles",
    "stationary": "model.profiles", "time_grid": "model.motion", "trapezoidal": "model.profiles",
    "SolverSettings": "solvers.settings", "SOLVERS": "solvers",
    "SimulationResult": "analysis.simulation", "simulate": "analysis.simulation",
    "EnergyHistory": "analysis.energy", "stability": "analysis.stability",
    "clearance": "analysis.clearance", "ClearanceResult": "analysis.clearance",
    "peak": "analysis.summary", "Shaft": "model.shaft", "GuideLayout": "model.guides",
    "Load": "model.loads", "Coriolis": "model.loads", "AirLoad": "model.loads",
    "Pulse": "model.loads", "TableLoad": "model.loads", "Ramp": "model.loads",
    "StabilityResult": "analysis.stability", "VARIABLES": "analysis.variables",
    "design": "analysis.design", "DesignResult": "analysis.design", "CaseKey": "analysis.case",
    "verify": "analysis.verify",
    "Passing": "model.loads", "Partner": "model.pair",
    "frozen_modes": "model.impulse", "half_sine_shock": "model.impulse",
}

__all__ = ["__version__", "CaseFileError", "EnvironmentFault", "HoistsimError",
           "ParameterError", "SolverError", *_PUBLIC]


def __getattr__(name: str):
    if name in _PUBLIC:
        value = getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'hoistsim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
