"""hoistsim: lateral dynamics of cable-guided hoisting systems with time-varying length.

SI units throughout: [m], [s], [kg], [N], [rad/s].  The public API:

>>> import hoistsim as hs
>>> case = hs.load_case("examples/paper.toml")          # doctest: +SKIP
>>> hs.natural_frequencies(case.hoist, [100.0], 6)      # doctest: +SKIP
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("hoistsim")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

from .case import Case, load_case
from .errors import CaseFileError, HoistsimError, ParameterError, SolverError
from .excitation import NoExcitation, Sines, TableExcitation, sine
from .frequencies import (
    METHODS,
    Crossing,
    FrequencyHistory,
    frequencies_along,
    natural_frequencies,
    resonance_crossings,
)
from .model import Hoist
from .motion import MotionState, TableProfile, s_curve, stationary, time_grid, trapezoidal
from .response import SimulationResult, simulate

__all__ = [
    "__version__",
    "Case", "load_case",
    "CaseFileError", "HoistsimError", "ParameterError", "SolverError",
    "NoExcitation", "Sines", "TableExcitation", "sine",
    "METHODS", "Crossing", "FrequencyHistory",
    "frequencies_along", "natural_frequencies", "resonance_crossings",
    "Hoist",
    "MotionState", "TableProfile", "s_curve", "stationary", "time_grid", "trapezoidal",
    "SimulationResult", "simulate",
]
