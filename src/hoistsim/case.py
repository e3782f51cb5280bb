"""TOML case files: the contract between a hoist engineer and hoistsim.

A case file has the tables ``[system]``, ``[motion]``, ``[excitation]``,
``[solver]``, ``[output]`` and optionally ``[initial]`` (see ``examples/paper.toml``
and docs/case-file.md).  :func:`load_case` validates the *whole* file before
anything is computed: unknown keys, wrong types, NaN/inf, impossible physics
(non-positive densities, masses, lengths, tension or time step; ``a_max >= g``,
which would make the rope slack; a conveyance outside the guide ropes; negative
output points).  Every error is a :class:`~hoistsim.errors.CaseFileError` whose
message names the key, the value and the fix.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import excitation as exc
from . import motion as mot
from .errors import CaseFileError, ParameterError
from .model import Hoist

__all__ = [
    "Case", "SolverSettings", "OutputSettings", "InitialState", "load_case", "case_from_dict",
]


# ----------------------------------------------------------------------------
# the schema: key -> (type, unit, required)
# ----------------------------------------------------------------------------
_NUM = "number"
_INT = "integer"
_STR = "string"
_LIST = "list of numbers"

_SCHEMA: dict[str, dict[str, tuple[str, str, bool]]] = {
    "system": {
        "rho1": (_NUM, "kg/m", True),
        "rho2": (_NUM, "kg/m", True),
        "m1": (_NUM, "kg", True),
        "L": (_NUM, "m", True),
        "T0": (_NUM, "N", True),
        "g": (_NUM, "m/s^2", False),
        "guide_stiffness": (_STR, "", False),
    },
    "motion": {
        "profile": (_STR, "", True),
        "l_start": (_NUM, "m", False),
        "l_end": (_NUM, "m", False),
        "v_max": (_NUM, "m/s", False),
        "a_max": (_NUM, "m/s^2", False),
        "j_max": (_NUM, "m/s^3", False),
        "duration": (_NUM, "s", False),
        "file": (_STR, "", False),
        "smoothing": (_NUM, "", False),
    },
    "excitation": {
        "kind": (_STR, "", True),
        "amplitude": (_NUM, "m", False),
        "frequency": (_NUM, "rad/s", False),
        "phase": (_NUM, "rad", False),
        "amplitudes": (_LIST, "m", False),
        "frequencies": (_LIST, "rad/s", False),
        "phases": (_LIST, "rad", False),
        "file": (_STR, "", False),
        "smoothing": (_NUM, "", False),
    },
    "solver": {
        "modes": (_INT, "", False),
        "dt": (_NUM, "s", False),
        "t_end": (_NUM, "s", False),
        "formulation": (_STR, "", False),
        "basis": (_STR, "", False),
        "beta": (_NUM, "", False),
        "gamma": (_NUM, "", False),
        "quadrature": (_INT, "", False),
        "method": (_STR, "", False),
        "elements": (_INT, "", False),
        "order": (_INT, "", False),
    },
    "output": {
        "above_mass": (_LIST, "m", False),
        "depths": (_LIST, "m", False),
        "field_points": (_INT, "", False),
    },
    "initial": {
        "kind": (_STR, "", True),
        "amplitude": (_NUM, "m", False),
    },
}
_REQUIRED_TABLES = ("system", "motion")
_PROFILE_KEYS = {
    "trapezoidal": ("l_start", "l_end", "v_max", "a_max"),
    "s-curve": ("l_start", "l_end", "v_max", "a_max", "j_max"),
    "table": ("file",),
    "stationary": ("l_start", "duration"),
}
_EXCITATION_KEYS = {
    "none": (),
    "sine": ("amplitude", "frequency"),
    "sines": ("amplitudes", "frequencies"),
    "table": ("file",),
}


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings.

    Attributes
    ----------
    modes : int
        Number of modes (Galerkin) or of reported frequencies.
    dt : float
        Time step [s].
    t_end : float or None
        End time [s]; None means the end of the motion.
    formulation : {"consistent", "paper"}
        Galerkin formulation (docs/theory.md §6–§7).
    basis : {"true", "amm"}
        Time-varying true modes or assumed modes.
    beta, gamma : float
        Newmark parameters (average acceleration: 1/4, 1/2).
    quadrature : int or None
        Gauss–Legendre points along the rope (default 2·modes + 12).
    method : {"modal", "direct"}
        Galerkin + Newmark, or the spectral-element solution of the PDE.
    elements, order : int
        Direct solver: number of spectral elements and their polynomial order.
    """

    modes: int = 20
    dt: float = 0.01
    t_end: float | None = None
    formulation: str = "consistent"
    basis: str = "true"
    beta: float = 0.25
    gamma: float = 0.5
    quadrature: int | None = None
    method: str = "modal"
    elements: int = 16
    order: int = 6


@dataclass(frozen=True)
class OutputSettings:
    """What to report.

    Attributes
    ----------
    above_mass : tuple of float
        Distances above the conveyance of the rope points to follow [m].
    depths : tuple of float
        Fixed depths below the head sheave at which to follow the rope [m].
    field_points : int
        If > 0, store the field y(x, t) on this many points ξ = x/l.
    """

    above_mass: tuple[float, ...] = (30.0,)
    depths: tuple[float, ...] = ()
    field_points: int = 0


@dataclass(frozen=True)
class InitialState:
    """Initial lateral state.

    Attributes
    ----------
    kind : {"rest", "sine"}
        ``rest``: q = q̇ = 0 (the paper's); ``sine``: y(x,0) = amplitude·sin(πx/l(0)) at rest.
    amplitude : float
        [m], for ``sine``.
    """

    kind: str = "rest"
    amplitude: float = 0.0


@dataclass(frozen=True)
class Case:
    """Everything one hoist case file describes.

    Attributes
    ----------
    hoist : Hoist
    motion : callable ``t -> MotionState``
    excitation : Excitation
    solver : SolverSettings
    output : OutputSettings
    initial : InitialState
    source : dict
        The parsed case file, as read (for provenance in output files).
    path : Path or None
    """

    hoist: Hoist
    motion: Any
    excitation: exc.Excitation
    solver: SolverSettings = field(default_factory=SolverSettings)
    output: OutputSettings = field(default_factory=OutputSettings)
    initial: InitialState = field(default_factory=InitialState)
    source: dict = field(default_factory=dict, compare=False)
    path: Path | None = None

    @property
    def t_end(self) -> float:
        """End time of the run [s]: ``solver.t_end`` or the end of the motion."""
        return self.solver.t_end if self.solver.t_end is not None else self.motion.duration

    def time_grid(self) -> np.ndarray:
        """The solver's time grid, ``(n_steps + 1,)`` [s]."""
        return mot.time_grid(self.t_end, self.solver.dt)

    def source_text(self) -> str:
        """The case file as TOML-like text (for NetCDF attributes)."""
        lines = []
        for table, body in self.source.items():
            lines.append(f"[{table}]")
            lines += [f"{k} = {v!r}" for k, v in body.items()]
        return "\n".join(lines)


# ----------------------------------------------------------------------------
def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file.

    Raises
    ------
    CaseFileError
        If the file is missing, malformed or describes an impossible hoist; the
        message names the key, the value and the fix.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseFileError(f"case file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseFileError(f"case file {str(path)!r} cannot be read: {err}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseFileError(
            f"case file {str(path)!r} is not valid TOML ({err}); check the quoting and the "
            "[table] headers near that line"
        ) from None
    return case_from_dict(data, base=path.parent, path=path)


def case_from_dict(data: dict, *, base: Path | None = None, path: Path | None = None) -> Case:
    """Validate a parsed case (``dict`` of tables) and build a :class:`Case`."""
    base = base or Path(".")
    _check_schema(data)
    try:
        return _build(data, base, path)
    except CaseFileError:
        raise
    except ParameterError as err:
        msg = str(err)
        # messages from the model name bare parameters; add the table
        for table, keys in _SCHEMA.items():
            for key in keys:
                msg = msg.replace(f"`{key}`", f"`{table}.{key}`")
        raise CaseFileError(msg) from None


def _check_schema(data: dict) -> None:
    for table in data:
        if table not in _SCHEMA:
            raise CaseFileError(
                f"unknown table [{table}] in the case file; known tables are "
                + ", ".join(f"[{t}]" for t in _SCHEMA)
            )
    for table in _REQUIRED_TABLES:
        if table not in data:
            raise CaseFileError(
                f"the case file has no [{table}] table; add it (see examples/paper.toml)"
            )
    for table, body in data.items():
        if not isinstance(body, dict):
            raise CaseFileError(f"`{table}` must be a [table], not {type(body).__name__}")
        schema = _SCHEMA[table]
        for key, value in body.items():
            if key not in schema:
                raise CaseFileError(
                    f"unknown key `{table}.{key}` = {value!r}; known keys of [{table}] are "
                    + ", ".join(schema)
                )
            kind, unit, _ = schema[key]
            _check_type(f"{table}.{key}", value, kind, unit)
        for key, (_, _, required) in schema.items():
            if required and key not in body:
                raise CaseFileError(f"`{table}.{key}` is missing; add it to [{table}]")


def _check_type(name: str, value, kind: str, unit: str) -> None:
    u = f" [{unit}]" if unit else ""
    if kind == _STR:
        if not isinstance(value, str):
            raise CaseFileError(f"`{name}` = {value!r} must be a string (in quotes)")
        return
    if kind == _INT:
        if isinstance(value, bool) or not isinstance(value, int):
            raise CaseFileError(f"`{name}` = {value!r} must be a whole number")
        return
    if kind == _NUM:
        _check_number(name, value, u)
        return
    if kind == _LIST:
        if not isinstance(value, list):
            raise CaseFileError(f"`{name}` = {value!r} must be a list of numbers{u}, e.g. [30.0]")
        for k, item in enumerate(value):
            _check_number(f"{name}[{k}]", item, u)


def _check_number(name: str, value, u: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise CaseFileError(f"`{name}` = {value!r} must be a number{u}")
    if not math.isfinite(value):
        raise CaseFileError(f"`{name}` = {value!r} must be a finite number{u}")


def _need(table: str, body: dict, keys, what: str) -> None:
    for key in keys:
        if key not in body:
            raise CaseFileError(f"`{table}.{key}` is missing; {what} needs it")


def _read_table(base: Path, name: str, file: str) -> tuple[np.ndarray, np.ndarray]:
    p = (base / file).resolve()
    try:
        arr = np.loadtxt(p, delimiter=",", comments="#", ndmin=2, skiprows=_header_rows(p))
    except FileNotFoundError:
        raise CaseFileError(f"`{name}` = {file!r}: no such file ({p})") from None
    except (OSError, ValueError) as err:
        raise CaseFileError(
            f"`{name}` = {file!r} is not a CSV of two numeric columns: {err}"
        ) from None
    if arr.shape[1] != 2:
        raise CaseFileError(
            f"`{name}` = {file!r} must have exactly two columns, has {arr.shape[1]}"
        )
    return arr[:, 0], arr[:, 1]


def _header_rows(p: Path) -> int:
    try:
        first = p.read_text(encoding="utf-8").splitlines()[0]
    except (OSError, IndexError, UnicodeDecodeError):
        return 0
    try:
        [float(x) for x in first.split(",")]
        return 0
    except ValueError:
        return 1


def _build(data: dict, base: Path, path: Path | None) -> Case:
    s = data["system"]
    hoist = Hoist(
        rho1=s["rho1"], rho2=s["rho2"], m1=s["m1"], L=s["L"], T0=s["T0"],
        g=s.get("g", 9.81), guide_stiffness=s.get("guide_stiffness", "paper"),
    )
    motion = _build_motion(data["motion"], hoist, base)
    excitation = _build_excitation(data.get("excitation", {"kind": "none"}), base)
    sv = data.get("solver", {})
    modes = sv.get("modes", 20)
    if modes < 1:
        raise CaseFileError(f"`solver.modes` = {modes} must be at least 1")
    dt = sv.get("dt", 0.01)
    if dt <= 0:
        raise CaseFileError(f"`solver.dt` = {dt:g} s must be positive; e.g. dt = 0.01")
    t_end = sv.get("t_end")
    if t_end is not None and t_end <= 0:
        raise CaseFileError(f"`solver.t_end` = {t_end:g} s must be positive")
    if t_end is not None and dt > t_end:
        raise CaseFileError(f"`solver.dt` = {dt:g} s is longer than `solver.t_end` = {t_end:g} s")
    if t_end is None and dt > motion.duration:
        raise CaseFileError(
            f"`solver.dt` = {dt:g} s is longer than the motion ({motion.duration:g} s)"
        )
    solver = SolverSettings(int(modes), float(dt), t_end, **_solver_options(sv, int(modes)))
    out = data.get("output", {})
    above = tuple(float(d) for d in out.get("above_mass", [30.0]))
    for k, d in enumerate(above):
        if d < 0:
            raise CaseFileError(
                f"`output.above_mass[{k}]` = {d:g} m is negative: it is a distance *above* "
                "the conveyance; use a value >= 0"
            )
    depths = tuple(float(d) for d in out.get("depths", []))
    for k, d in enumerate(depths):
        if not 0.0 <= d <= hoist.L:
            raise CaseFileError(
                f"`output.depths[{k}]` = {d:g} m must lie between the head sheave (0) and the "
                f"guide anchors (L = {hoist.L:g} m)"
            )
    field_points = out.get("field_points", 0)
    if field_points < 0 or field_points == 1:
        raise CaseFileError(
            f"`output.field_points` = {field_points} must be 0 (no field) or at least 2"
        )
    return Case(
        hoist, motion, excitation, solver, OutputSettings(above, depths, int(field_points)),
        _initial(data.get("initial", {"kind": "rest"})), data, path,
    )


def _choice(name: str, value: str, options: dict[str, str]) -> str:
    """``value`` if it is one of ``options`` (value -> what it means), else a CaseFileError."""
    if value not in options:
        listed = " or ".join(f'"{k}" ({v})' for k, v in options.items())
        raise CaseFileError(f"`{name}` = {value!r} is not known; use {listed}")
    return value


def _solver_options(sv: dict, modes: int) -> dict:
    formulation = _choice("solver.formulation", sv.get("formulation", "consistent"),
                          {"consistent": "the weak form, default",
                           "paper": "Eq. (23) as printed"})
    basis = _choice("solver.basis", sv.get("basis", "true"),
                    {"true": "time-varying true modes, default", "amm": "assumed modes"})
    beta, gamma = sv.get("beta", 0.25), sv.get("gamma", 0.5)
    if not 0.0 <= beta <= 0.5:
        raise CaseFileError(f"`solver.beta` = {beta:g} must lie in [0, 0.5]; 0.25 is standard")
    if not 0.0 < gamma <= 1.0:
        raise CaseFileError(f"`solver.gamma` = {gamma:g} must lie in (0, 1]; 0.5 is standard")
    quadrature = sv.get("quadrature")
    if quadrature is not None and quadrature < modes + 2:
        raise CaseFileError(
            f"`solver.quadrature` = {quadrature} is too few points for {modes} modes; "
            f"use at least {modes + 2} (default {2 * modes + 12})"
        )
    method = _choice("solver.method", sv.get("method", "modal"),
                     {"modal": "Galerkin, default", "direct": "spectral elements"})
    elements, order = sv.get("elements", 16), sv.get("order", 6)
    for key, value in (("elements", elements), ("order", order)):
        if value < 1:
            raise CaseFileError(f"`solver.{key}` = {value} must be at least 1")
    return {"formulation": formulation, "basis": basis, "beta": float(beta),
            "gamma": float(gamma), "quadrature": quadrature, "method": method,
            "elements": int(elements), "order": int(order)}


def _initial(ini: dict) -> InitialState:
    kind = ini["kind"]
    if kind == "rest":
        if "amplitude" in ini:
            raise CaseFileError("`initial.amplitude` is given but `initial.kind` = \"rest\"; "
                                "use kind = \"sine\" or drop the amplitude")
        return InitialState()
    if kind == "sine":
        if "amplitude" not in ini:
            raise CaseFileError("`initial.amplitude` is missing; kind = \"sine\" needs it [m]")
        return InitialState("sine", float(ini["amplitude"]))
    raise CaseFileError(
        f"`initial.kind` = {kind!r} is not known; use \"rest\" (q = dq/dt = 0) or \"sine\""
    )


def _build_motion(m: dict, hoist: Hoist, base: Path):
    profile = m["profile"]
    if profile not in _PROFILE_KEYS:
        raise CaseFileError(
            f"`motion.profile` = {profile!r} is not known; use one of "
            + ", ".join(f'"{p}"' for p in _PROFILE_KEYS)
        )
    _need("motion", m, _PROFILE_KEYS[profile], f'profile = "{profile}"')
    if profile == "table":
        t, l = _read_table(base, "motion.file", m["file"])
        motion = mot.TableProfile(t, l, m.get("smoothing"))
        st = motion(np.linspace(0.0, motion.duration, 20 * t.size))
        hoist.check_length("motion.file", st.length)
        hoist.check_acceleration("motion.file", st.acceleration)
        return motion
    for key in ("l_start", "l_end"):
        if key not in m:
            continue
        value = m[key]
        if not 0.0 < value <= hoist.L:
            raise CaseFileError(
                f"`motion.{key}` = {value:g} m puts the conveyance outside the guide ropes: "
                f"it needs 0 < {key} <= system.L = {hoist.L:g} m"
            )
    if profile == "stationary":
        return mot.stationary(m["l_start"], m["duration"])
    if m["a_max"] >= hoist.g:
        raise CaseFileError(
            f"`motion.a_max` = {m['a_max']:g} m/s^2 would make the rope slack (the tension is "
            f"proportional to g - a): it needs a_max < g = {hoist.g:g} m/s^2"
        )
    if profile == "trapezoidal":
        return mot.trapezoidal(m["l_start"], m["l_end"], m["v_max"], m["a_max"])
    return mot.s_curve(m["l_start"], m["l_end"], m["v_max"], m["a_max"], m["j_max"])


def _build_excitation(e: dict, base: Path) -> exc.Excitation:
    kind = e.get("kind", "none")
    if kind not in _EXCITATION_KEYS:
        raise CaseFileError(
            f"`excitation.kind` = {kind!r} is not known; use one of "
            + ", ".join(f'"{k}"' for k in _EXCITATION_KEYS)
        )
    _need("excitation", e, _EXCITATION_KEYS[kind], f'kind = "{kind}"')
    if kind == "none":
        return exc.NoExcitation()
    if kind == "sine":
        return exc.sine(e["amplitude"], e["frequency"], e.get("phase", 0.0))
    if kind == "sines":
        amps = e["amplitudes"]
        phases = e.get("phases", [0.0] * len(amps))
        return exc.Sines(tuple(amps), tuple(e["frequencies"]), tuple(phases))
    t, v = _read_table(base, "excitation.file", e["file"])
    return exc.TableExcitation(t, v, e.get("smoothing", 0.0))
