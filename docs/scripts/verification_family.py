"""The study family of issue 24, item 1: do the claimed errors of a default run bound the
true ones?

A seeded family of hoists (``numpy.random.default_rng(2026)``) drawn across the physical
ranges — depths 50–3000 m, end lengths down to 1 % of the depth, conveyances 1 kg–50 t,
speeds 0.5–20 m/s, lowering and hoisting, to the guide anchors and not, frozen and
moving, with and without each load kind — is run at the defaults (``hoistsim.simulate(case)``)
and against a converged reference: the direct solver at ``rtol = 1e-8`` on 48 graded
elements, itself checked by a second refinement (64 elements, ``rtol = 5e-9``; a third, 96
elements at ``2e-9``, where the first two differ by more than a tenth of the default's
error). Every run is on the same output grid (``solver.dt``, ``t_end``), so no
interpolation enters.

Run from the repository root, one process (the references take about an hour on one core
the first time; they are cached under ``~/.cache/hoistsim-family``, or ``$HOISTSIM_FAMILY_CACHE``,
keyed by a hash of the case's TOML text and the reference's settings)::

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python docs/scripts/verification_family.py
    ... --defaults-only      # only the default runs; every reference from the cache
    ... --cases 0,5,9        # a subset (ids)

It writes docs/figures/verification_family.csv and docs/figures/verification_family.png
and prints the table (markdown) that docs/verification.md §9 shows.

The bounds of the issue: ``true/1.5 <= claimed <= max(10 true, rtol/10)`` for the sway and
for the energy, and every default answer within ``rtol`` or flagged ``reliable = 0`` with a
warning.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CACHE = Path(os.environ.get("HOISTSIM_FAMILY_CACHE",
                           Path.home() / ".cache" / "hoistsim-family"))
FIGURES = ROOT / "docs" / "figures"
SEED = 2026
N_CASES = 44
#: the reference ladder: (elements, order, rtol); the first two always, the third only
#: where the first two do not agree to a tenth of the default's error (or 1e-7)
LADDER = ((48, 6, 1e-8), (64, 6, 5e-9), (96, 6, 2e-9))
REF_FLOOR = 1e-7
#: the bounds of issue 24
LOW, HIGH = 1.5, 10.0

# ----------------------------------------------------------------------------------------
# the family


@dataclass
class Spec:
    """One drawn hoist: its case-file tables and what it is drawn to stand for."""

    id: int
    tags: tuple[str, ...]
    tables: dict
    table_load: str | None = None  # CSV text of a [[loads]] kind = "table"
    redraws: int = 0

    @property
    def toml(self) -> str:
        return to_toml(self.tables)

    def key(self, ladder_step) -> str:
        text = self.toml + (self.table_load or "") + json.dumps(ladder_step)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _logu(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _round(x, digits=4):
    return float(f"{x:.{digits}g}")


def _draw(rng, i: int) -> tuple[tuple[str, ...], dict, str | None]:
    """One hoist; the classes cycle with coprime periods so that they all meet."""
    motion_class = ("anchors", "short-end", "between", "frozen")[i % 4]
    mass_class = ("light", "medium", "heavy")[i % 3]
    deep = i % 5 == 0
    tags = [motion_class, mass_class] + (["deep"] if deep else [])

    L = _logu(rng, 2000.0, 3000.0) if deep else _logu(rng, 50.0, 2000.0)
    m1 = {"light": lambda: _logu(rng, 1.0, 10.0),
          "medium": lambda: _logu(rng, 10.0, 1.0e4),
          "heavy": lambda: _logu(rng, 1.0e4, 5.0e4)}[mass_class]()
    # a rope and guides that go with the conveyance (the paper: 530 kg, 1.8 kg/m, 3e4 N, 1 kg/m;
    # a deep 30 t skip: 8 kg/m, 2e5 N, 6 kg/m)
    rho1 = min(max(0.6 * (m1 / 100.0) ** 0.45 * 10 ** rng.uniform(-0.4, 0.4), 0.02), 15.0)
    T0 = min(max(3.0e4 * (m1 / 530.0) ** 0.35 * 10 ** rng.uniform(-0.3, 0.3), 2.0e3), 4.0e5)
    rho2 = min(max((T0 / 3.0e4) ** 0.5 * 10 ** rng.uniform(-0.2, 0.2), 0.1), 8.0)
    count = int(rng.choice([2, 2, 4]))
    system = {"rho1": _round(rho1), "m1": _round(m1), "L": _round(L),
              "guide_stiffness": str(rng.choice(["paper", "exact"]))}
    guides = None
    if count == 2:
        system |= {"T0": _round(T0), "rho2": _round(rho2)}
    else:
        guides = {"count": 4, "T0": _round(T0 / 2), "rho2": _round(rho2 / 2)}
    L = system["L"]

    v = _logu(rng, 0.5, 20.0)
    if motion_class == "frozen":
        l0 = _logu(rng, 0.01 * L, 0.95 * L)
        if rng.uniform() < 0.3:
            l0 = rng.uniform(0.01, 0.02) * L
            tags.append("short-rope")
        motion = {"profile": "stationary", "l_start": _round(l0), "duration":
                  _round(rng.uniform(20.0, 30.0), 3)}
        v = 0.0
    else:
        a_max = _round(rng.uniform(0.3, 1.2), 3)
        wind = rng.uniform(10.0, 40.0)  # [s] of travel at v
        if motion_class == "anchors":
            travel = min(v * wind, 0.99 * L)
            l_start, l_end = L - travel, L
        elif motion_class == "short-end":
            l_end = rng.uniform(0.01, 0.02) * L
            travel = min(v * wind, L - l_end)
            l_start = l_end + travel
            if l_start >= L:
                l_start = L * 0.999
        else:
            travel = min(v * wind, 0.9 * L)
            lo = rng.uniform(0.03 * L, 0.97 * L - travel)
            l_start, l_end = (lo, lo + travel) if rng.uniform() < 0.5 else (lo + travel, lo)
        l_start, l_end = _round(l_start, 6), (L if motion_class == "anchors" else
                                              _round(l_end, 6))
        tags.append("lowering" if l_end > l_start else "hoisting")
        motion = {"profile": "trapezoidal", "l_start": l_start, "l_end": l_end,
                  "v_max": _round(v, 3), "a_max": a_max}

    tables = {"system": system}
    if guides:
        tables["guides"] = guides
    tables["motion"] = motion
    if rng.uniform() < 0.75:
        tables["excitation"] = {"kind": "sine", "amplitude": _round(_logu(rng, 0.003, 0.03), 3),
                                "frequency": _round(_logu(rng, 0.3, 15.0), 4)}
    if rng.uniform() < 0.2:
        tables["initial"] = {"kind": "sine", "amplitude": _round(_logu(rng, 0.005, 0.05), 3)}

    loads, table_load = [], None
    moving = motion["profile"] != "stationary"
    if moving and rng.uniform() < 0.3:
        loads.append({"kind": "coriolis", "latitude": _round(rng.uniform(-60, 60), 3),
                      "east": str(rng.choice(["x", "y"]))})
    if rng.uniform() < 0.3:
        area = min(max(m1 / 3000.0, 0.05), 10.0)
        loads.append({"kind": "air", "coefficient": _round(rng.uniform(-0.1, 0.1), 3),
                      "area": _round(area, 3),
                      "air_velocity": _round(rng.uniform(-10.0, 10.0), 3),
                      "axis": str(rng.choice(["x", "y"]))})
    if moving and rng.uniform() < 0.3:
        lo, hi = sorted((motion["l_start"], motion["l_end"]))
        loads.append({"kind": "pulse", "peak": _round(m1 * _logu(rng, 0.02, 0.3), 3),
                      "duration": _round(rng.uniform(0.3, 1.5), 3),
                      "depth": _round(lo + rng.uniform(0.2, 0.8) * (hi - lo), 5),
                      "axis": str(rng.choice(["x", "y"]))})
    if rng.uniform() < 0.25:
        t_end = motion.get("duration") or 20.0
        t = np.round(np.arange(0.0, 0.8 * t_end, 0.1), 6)
        t1, width = rng.uniform(0.1, 0.5) * t_end, rng.uniform(1.0, 5.0)
        F = m1 * _logu(rng, 0.01, 0.1) * np.sin(np.pi * np.clip((t - t1) / width, 0, 1)) ** 2
        table_load = "t,F\n" + "".join(f"{a:.6g},{b:.6g}\n" for a, b in zip(t, F, strict=True))
        loads.append({"kind": "table", "file": "TABLE", "axis": str(rng.choice(["x", "y"]))})
    if loads:
        tables["loads"] = loads
    x_source = ("excitation" in tables or "initial" in tables
                or any(ld.get("axis", ld.get("east")) == "x" for ld in loads))
    if not x_source:
        tables["excitation"] = {"kind": "sine", "amplitude": 0.01,
                                "frequency": _round(_logu(rng, 0.3, 15.0), 4)}
    tags += [f"{ld['kind']}" for ld in loads]
    return tuple(tags), tables, table_load


def family(n: int = N_CASES, seed: int = SEED) -> tuple[list[Spec], int]:
    """The family: ``(specs, refused)``, ``refused`` the draws the validation refused (each
    redrawn)."""
    rng = np.random.default_rng(seed)
    specs, refused = [], 0
    for i in range(n):
        for attempt in range(50):
            tags, tables, table_load = _draw(rng, i)
            spec = Spec(i, tags, tables, table_load, attempt)
            try:
                check(spec)
            except Exception as err:  # noqa: BLE001 - a refusal: draw again
                refused += 1
                spec.tables["refusal"] = str(err)
                continue
            break
        else:
            raise RuntimeError(f"case {i}: 50 draws refused")
        specs.append(spec)
    return specs, refused


#: the slow-tier test's subset: four short hoists of different classes, each cheap to
#: check against :data:`QUICK_LADDER` (tests/test_verification_family.py)
QUICK = (
    Spec(100, ("frozen", "light", "short-rope"), {
        "system": {"rho1": 0.1, "m1": 3.0, "L": 300.0, "T0": 4000.0, "rho2": 0.3},
        "motion": {"profile": "stationary", "l_start": 5.0, "duration": 3.0},
        "excitation": {"kind": "sine", "amplitude": 0.01, "frequency": 4.0}}),
    Spec(101, ("short-end", "heavy", "hoisting", "coriolis"), {
        "system": {"rho1": 8.0, "m1": 20000.0, "L": 200.0, "guide_stiffness": "exact"},
        "guides": {"count": 4, "T0": 60000.0, "rho2": 1.5},
        "motion": {"profile": "trapezoidal", "l_start": 6.0, "l_end": 3.0, "v_max": 1.5,
                   "a_max": 0.8},
        "excitation": {"kind": "sine", "amplitude": 0.01, "frequency": 1.5},
        "loads": [{"kind": "coriolis", "latitude": -26.2, "east": "y"}]}),
    Spec(102, ("anchors", "medium", "lowering", "pulse"), {
        "system": {"rho1": 1.8, "m1": 530.0, "L": 60.0, "T0": 30000.0, "rho2": 1.0},
        "motion": {"profile": "trapezoidal", "l_start": 54.0, "l_end": 60.0, "v_max": 2.0,
                   "a_max": 0.75},
        "excitation": {"kind": "sine", "amplitude": 0.01, "frequency": 3.0},
        "loads": [{"kind": "pulse", "peak": 100.0, "duration": 0.5, "depth": 57.0,
                   "axis": "x"}]}),
    Spec(103, ("frozen", "medium", "deep", "air"), {
        "system": {"rho1": 3.0, "m1": 3000.0, "L": 2500.0, "T0": 60000.0, "rho2": 1.5},
        "motion": {"profile": "stationary", "l_start": 400.0, "duration": 4.0},
        "excitation": {"kind": "sine", "amplitude": 0.01, "frequency": 1.0},
        "loads": [{"kind": "air", "coefficient": 0.05, "area": 2.0, "air_velocity": 6.0,
                   "axis": "x"}]}),
)
#: the test's references: cheaper than :data:`LADDER`, still checked by a second rung
QUICK_LADDER = ((24, 6, 1e-8), (32, 6, 5e-9), (48, 6, 2e-9))


def to_toml(tables: dict) -> str:
    """A case file's text (the few value types the family uses)."""

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v)) if isinstance(v, float) else str(v)

    out = []
    for name, body in tables.items():
        if name == "refusal":
            continue
        for item in body if isinstance(body, list) else [body]:
            out.append(f"[[{name}]]" if isinstance(body, list) else f"[{name}]")
            out += [f"{k} = {value(v)}" for k, v in item.items()]
            out.append("")
    return "\n".join(out)


def case_path(spec: Spec) -> Path:
    """The case file of ``spec`` in the cache (its table load beside it)."""
    folder = CACHE / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    text = spec.toml
    if spec.table_load is not None:
        digest = hashlib.sha256(spec.table_load.encode()).hexdigest()[:12]
        (folder / f"load_{digest}.csv").write_text(spec.table_load)
        text = text.replace('"TABLE"', f'"load_{digest}.csv"')
    path = folder / f"case_{spec.id:02d}.toml"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path


def build(spec: Spec):
    import hoistsim as hs

    return hs.load_case(case_path(spec))


def check(spec: Spec) -> None:
    """What ``simulate`` refuses before it integrates (the case file's validation, the
    loads' checks, the lengths and accelerations, the memory budget)."""
    from hoistsim.analysis.budget import check_api_run
    from hoistsim.analysis.sanity import check_load_sizes, check_pulses, check_resolution
    from hoistsim.model.loads import prepare_loads

    case = build(spec)
    settings = case.solver
    check_api_run(case, settings)
    time_ = case.time_grid()
    loads = prepare_loads(case.loads, case.hoist, case.motion)
    check_pulses(loads, settings)
    check_resolution(case, loads, settings)
    st = case.motion(time_)
    check_load_sizes(case.hoist, st, loads)
    case.hoist.check_length("motion length", st.length)


# ----------------------------------------------------------------------------------------
# runs


def _reference_run(case, elements: int, order: int, rtol: float):
    """The direct solver at ``rtol`` on ``elements`` graded elements, without its own run on
    2/3 of the elements (the ladder is the check)."""
    import hoistsim as hs

    try:
        from hoistsim.analysis import simulation as sim
        from hoistsim.model.loads import prepare_loads
        from hoistsim.solvers import get_solver

        s = case.solver.replace(method="direct", rtol=rtol, elements=elements, order=order,
                                mesh="graded")
        s = s.derive(modes=s.n_modes)
        c = case.derive(solver=s)
        loads = prepare_loads(c.loads, c.hoist, c.motion)
        x, y = sim._solve(c, s, get_solver("direct"), c.time_grid(), loads, False,
                          estimate=False)
        return sim._result(c, s, "direct", *x, y)
    except (ImportError, AttributeError, TypeError):  # the internals moved: the public run
        return hs.simulate(case, method="direct", rtol=rtol, elements=elements, order=order,
                           mesh="graded")


def reference(spec: Spec, case, step: int, ladder=LADDER) -> dict:
    """Rung ``step`` of ``ladder`` for ``spec``, from the cache or computed."""
    elements, order, rtol = ladder[step]
    path = _ref_path(spec, ladder[step])
    if path.exists():
        with np.load(path) as z:
            return {k: z[k] for k in z.files}
    t0 = time.perf_counter()
    r = _reference_run(case, elements, order, rtol)
    wall = time.perf_counter() - t0
    out = {"time": r.time, "Y": r.mass_displacement, "E": r.energy.energy,
           "length": r.kin.l, "wall": np.array(wall),
           "steps": np.array(r.settings.get("steps", -1))}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **out)
    return out


def rel(a, b, keep, scale: float = math.nan) -> float:
    """``max|a − b| / max(max|b|, scale)`` over the samples ``keep`` (``scale``: the run's
    ``error_scale`` [m], what its sway claims are relative to; NaN: none)."""
    a, b = np.asarray(a)[keep], np.asarray(b)[keep]
    top = float(np.max(np.abs(b)))
    return float(np.max(np.abs(a - b)) / (max(top, scale) if math.isfinite(scale) else top))


def _nz(x) -> float:
    x = float(x) if x is not None else math.nan
    return 0.0 if math.isnan(x) else x


@dataclass
class Row:
    id: int
    tags: str
    L: float
    l_start: float
    l_end: float
    m1: float
    v: float
    loads: str
    sway_claimed: float = math.nan
    error_estimate: float = math.nan
    truncation_error: float = math.nan
    sway_true: float = math.nan
    sway_ratio: float = math.nan
    energy_claimed: float = math.nan
    energy_error: float = math.nan
    energy_balance_error: float = math.nan
    energy_true: float = math.nan
    energy_ratio: float = math.nan
    reliable: int = -1
    warnings: str = ""
    method: str = ""
    modes: int = 0
    elements: int = 0
    wall: float = math.nan
    ref_sway_error: float = math.nan
    ref_energy_error: float = math.nan
    ref_status: str = ""
    ref_wall: float = math.nan
    sway_bound: str = ""
    energy_bound: str = ""
    within_rtol: str = ""
    error: str = ""
    rtol: float = 1e-4
    t_end: float = math.nan
    #: where the true errors peak: time [s] and rope length [m]
    t_sway_max: float = math.nan
    l_sway_max: float = math.nan
    t_energy_max: float = math.nan
    l_energy_max: float = math.nan
    extra: dict = field(default_factory=dict, repr=False)


def bound(claimed: float, true: float, rtol: float) -> str:
    """``"ok"``, ``"under"`` (claimed < true/1.5) or ``"over"`` (claimed > max(10 true,
    rtol/10))."""
    if not (math.isfinite(claimed) and math.isfinite(true)):
        return "n/a"
    if claimed < true / LOW:
        return "under"
    if claimed > max(HIGH * true, rtol / 10.0):
        return "over"
    return "ok"


def run_case(spec: Spec, defaults_only: bool = False, ladder=LADDER) -> Row:
    """The default run of ``spec`` against its reference ``ladder`` (rungs of elements,
    order, rtol: the first two always, the next while the last two differ by more than
    max(true/10, 1e-7))."""
    import hoistsim as hs

    case = build(spec)
    m = spec.tables["motion"]
    row = Row(id=spec.id, tags=" ".join(spec.tags), L=spec.tables["system"]["L"],
              l_start=m["l_start"], l_end=m.get("l_end", m["l_start"]),
              m1=spec.tables["system"]["m1"], v=m.get("v_max", 0.0),
              loads="+".join(ld["kind"] for ld in spec.tables.get("loads", [])) or "-")
    try:
        t0 = time.perf_counter()
        res = hs.simulate(case)
        row.wall = time.perf_counter() - t0
    except Exception as err:  # noqa: BLE001 - a failed default is a row, not a crash
        row.error = f"{type(err).__name__}: {err}"
        return row
    attrs = res.to_xarray().attrs
    row.rtol = float(attrs["rtol"])
    row.t_end = float(res.time[-1])
    row.error_estimate = float(attrs["error_estimate"])
    row.truncation_error = float(attrs["truncation_error"])
    row.sway_claimed = _nz(row.error_estimate) + _nz(row.truncation_error)
    row.energy_balance_error = float(attrs["energy_balance_error"])
    row.energy_error = float(attrs.get("energy_error", math.nan))
    row.energy_claimed = (_nz(row.energy_error) if "energy_error" in attrs
                          else _nz(row.energy_balance_error))
    row.reliable = int(attrs["reliable"])
    row.warnings = str(attrs["warnings"])
    row.method = str(attrs.get("solver_method", ""))
    row.modes = int(attrs.get("solver_modes", 0))
    row.elements = int(attrs.get("solver_elements", 0) or 0)

    from hoistsim.analysis.accuracy import judged

    keep = judged(res.time, res.kin.l, case.hoist.L)
    # the sway's claims are relative to error_scale = max(max|Y|, atol/rtol) [m], not to
    # max|Y| alone: the truth is measured against the same scale
    scale = float(attrs.get("error_scale", math.nan))
    refs, ref_walls = [], []
    for step in range(len(ladder)):
        if step >= 2:
            need = max(row.sway_true / 10.0, REF_FLOOR)
            if row.ref_sway_error <= need:
                break
        path_hit = _ref_path(spec, ladder[step]).exists()
        if defaults_only and not path_hit:
            if step < 2:
                row.ref_status = "reference not cached"
                return row
            break
        ref = reference(spec, case, step, ladder)
        if ref["Y"].shape != res.mass_displacement.shape or not np.allclose(
                ref["time"], res.time, rtol=0, atol=1e-9):
            raise RuntimeError(f"case {spec.id}: the reference is on another grid")
        refs.append(ref)
        ref_walls.append(float(ref["wall"]))
        if len(refs) >= 2:
            row.ref_sway_error = rel(refs[-2]["Y"], refs[-1]["Y"], keep, scale)
            row.ref_energy_error = rel(refs[-2]["E"], refs[-1]["E"], keep)
        best = refs[-1]
        row.sway_true = rel(res.mass_displacement, best["Y"], keep, scale)
        row.energy_true = rel(res.energy.energy, best["E"], keep)
    if refs:
        for what, a, b in (("sway", res.mass_displacement, refs[-1]["Y"]),
                           ("energy", res.energy.energy, refs[-1]["E"])):
            k = int(np.argmax(np.where(keep, np.abs(np.asarray(a) - b), -1.0)))
            setattr(row, f"t_{what}_max", float(res.time[k]))
            setattr(row, f"l_{what}_max", float(res.kin.l[k]))
    row.ref_wall = sum(ref_walls)
    need = max(row.sway_true / 10.0, REF_FLOOR)
    row.ref_status = (f"converged ({len(refs)} rungs)" if row.ref_sway_error <= need
                      else "reference not converged")
    row.sway_ratio = row.sway_claimed / row.sway_true if row.sway_true > 0 else math.inf
    row.energy_ratio = row.energy_claimed / row.energy_true if row.energy_true > 0 else math.inf
    row.sway_bound = bound(row.sway_claimed, row.sway_true, row.rtol)
    row.energy_bound = bound(row.energy_claimed, row.energy_true, row.rtol)
    row.within_rtol = ("yes" if row.sway_true <= row.rtol else
                       "flagged" if row.reliable == 0 and row.warnings else "NO")
    return row


def _ref_path(spec: Spec, rung) -> Path:
    return CACHE / "refs" / f"{spec.id:02d}_{spec.key(rung)}.npz"


# ----------------------------------------------------------------------------------------
# outputs

COLUMNS = [f.name for f in dataclasses.fields(Row) if f.name != "extra"]


def write_csv(rows, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_fmt(getattr(r, c)) for c in COLUMNS])


def read_csv(path: Path) -> list[Row]:
    """The rows of a table :func:`write_csv` wrote (to redraw the plot and the markdown)."""
    types = {f.name: f.type for f in dataclasses.fields(Row) if f.name != "extra"}
    rows = []
    with path.open() as fh:
        for d in csv.DictReader(fh):
            rows.append(Row(**{k: (float(v) if types[k] == "float" else
                                   int(float(v)) if types[k] == "int" else v)
                               for k, v in d.items()}))
    return rows


def _fmt(x):
    if isinstance(x, float):
        return f"{x:.4g}"
    return x


def _e(x: float) -> str:
    if not math.isfinite(x):
        return "—" if math.isnan(x) else "inf"
    if x == 0:
        return "0"
    m, e = f"{x:.1e}".split("e")
    return f"{m}e{int(e)}"


def markdown(rows) -> str:
    head = ("| case | class | L [m] | l start → end [m] | m1 [kg] | v [m/s] | loads | method "
            "| claimed ΔY | true ΔY | ratio | claimed ΔE | true ΔE | ratio | reliable | wall [s] |")
    lines = [head, "|" + "---|" * 16]
    for r in rows:
        flag = lambda b: "" if b in ("ok", "n/a", "") else f" **{b}**"  # noqa: E731
        lines.append(
            f"| {r.id} | {r.tags} | {r.L:.4g} | {r.l_start:.4g} → {r.l_end:.4g} | {r.m1:.3g} "
            f"| {r.v:.3g} | {r.loads} | {r.method}"
            f"{' ' + str(r.elements) if r.method == 'direct' else ''} "
            f"| {_e(r.sway_claimed)} | {_e(r.sway_true)} | {_e(r.sway_ratio)}{flag(r.sway_bound)} "
            f"| {_e(r.energy_claimed)} | {_e(r.energy_true)} | {_e(r.energy_ratio)}"
            f"{flag(r.energy_bound)} | {r.reliable} | {r.wall:.1f} |")
    return "\n".join(lines)


def plot(rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2), constrained_layout=True)
    for ax, what in zip(axes, ("sway", "energy"), strict=True):
        pts = [(getattr(r, f"{what}_true"), getattr(r, f"{what}_claimed"), r) for r in rows
               if math.isfinite(getattr(r, f"{what}_true"))]
        if not pts:
            continue
        rtol = pts[0][2].rtol
        floor = 1e-12
        x = np.array([max(p[0], floor) for p in pts])
        y = np.array([max(p[1], floor) for p in pts])
        lo, hi = min(x.min(), y.min()) / 3, max(x.max(), y.max()) * 3
        g = np.geomspace(lo, hi, 200)
        ax.fill_between(g, g / LOW, np.maximum(HIGH * g, rtol / 10), color="0.9",
                        label="true/1.5 ≤ claimed ≤ max(10 true, rtol/10)")
        ax.plot(g, g, "k:", lw=0.8, label="claimed = true")
        ax.axvline(rtol, color="tab:red", lw=0.8, ls="--", label="rtol")
        ok = np.array([bound(p[1], p[0], rtol) == "ok" for p in pts])
        rel_ = np.array([p[2].reliable == 1 for p in pts])
        for sel, style, label in (
                (ok & rel_, dict(color="tab:blue"), "within the bounds"),
                (ok & ~rel_, dict(mfc="none", color="tab:blue"), "within, reliable = 0"),
                (~ok & rel_, dict(color="tab:red", marker="s"), "outside the bounds"),
                (~ok & ~rel_, dict(mfc="none", color="tab:red", marker="s"),
                 "outside, reliable = 0")):
            if sel.any():
                ax.loglog(x[sel], y[sel], ls="none", ms=5, **({"marker": "o"} | style),
                          label=label)
        for xi, yi, p in zip(x, y, pts, strict=True):
            ax.annotate(str(p[2].id), (xi, yi), fontsize=6, xytext=(2, 2),
                        textcoords="offset points")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_xlabel(f"true {what} error (against the reference)")
        ax.set_ylabel(f"claimed {what} error")
        ax.set_title({"sway": "sway: error_estimate + truncation_error",
                      "energy": "energy: energy_error (else energy_balance_error)"}[what],
                     fontsize=9)
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=4,
               fontsize=7, frameon=False)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--defaults-only", action="store_true",
                   help="recompute only the default runs; references from the cache")
    p.add_argument("--cases", default="", help="comma-separated case ids (default: all)")
    p.add_argument("-n", type=int, default=N_CASES, help="number of cases drawn")
    p.add_argument("--csv", default=str(FIGURES / "verification_family.csv"))
    p.add_argument("--png", default=str(FIGURES / "verification_family.png"))
    p.add_argument("--list", action="store_true", help="print the drawn family and stop")
    p.add_argument("--from-csv", action="store_true",
                   help="redraw the plot and the markdown table from --csv, running nothing")
    args = p.parse_args(argv)
    if args.from_csv:
        rows = read_csv(Path(args.csv))
        print(markdown(rows))
        plot(rows, Path(args.png))
        return 0
    specs, refused = family(args.n)
    print(f"{len(specs)} cases drawn (seed {SEED}); {refused} draws refused by the "
          "validation and redrawn", flush=True)
    if args.list:
        for s in specs:
            print(s.id, s.tags, json.dumps(s.tables))
        return 0
    if args.cases:
        wanted = {int(c) for c in args.cases.split(",")}
        specs = [s for s in specs if s.id in wanted]
    rows = []
    for s in specs:
        t0 = time.perf_counter()
        row = run_case(s, defaults_only=args.defaults_only)
        rows.append(row)
        print(f"case {s.id:2d} [{row.tags}] {row.method} true {_e(row.sway_true)} claimed "
              f"{_e(row.sway_claimed)} ({row.sway_bound}) | E true {_e(row.energy_true)} "
              f"claimed {_e(row.energy_claimed)} ({row.energy_bound}) | rel {row.reliable} "
              f"| ref {row.ref_status} Y {_e(row.ref_sway_error)} E "
              f"{_e(row.ref_energy_error)} {row.ref_wall:.0f} s | default {row.wall:.1f} s, "
              f"case {time.perf_counter() - t0:.0f} s {row.error}", flush=True)
        write_csv(rows, Path(args.csv))
    print(markdown(rows))
    plot(rows, Path(args.png))
    bad = [r for r in rows if r.sway_bound not in ("ok", "n/a") or
           r.energy_bound not in ("ok", "n/a") or r.within_rtol == "NO" or r.error]
    print(f"{len(bad)} of {len(rows)} cases outside the bounds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
