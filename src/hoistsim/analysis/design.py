"""The inverse design query: the least (or greatest) value of one case-file key for which a
clearance condition holds (docs/design.md).

The condition's margin ``g(v)`` — ``min_clearance_margin − X`` for
``min_clearance_margin >= X``, ``X − max_sway`` for ``max_sway <= X`` [m] — is evaluated by
one clearance check (:func:`~hoistsim.analysis.clearance.clearance`) of the case with the
key at ``v``; the condition holds where ``g(v) >= 0``.  The ends of the range and three
interior points are run first (a cheap test of monotonicity); the sign change of ``g``
that answers the query is then refined by Brent's method (bisection on a whole-number key)
until the bracket is at most the tolerance, and the value on the holding side of the
bracket is the answer.  Every run is a :class:`Trial` of the result, in the order run.

This module names the Python arguments (``key``, ``condition``, ``bounds``, ``tol``) in its
refusals; the command line renames them to its options.
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass

import numpy as np

from ..errors import HoistsimError, ParameterError
from .case import Case, CaseKey

__all__ = ["Condition", "DesignResult", "Trial", "design", "parse_condition", "measure",
           "CONDITIONS", "CSV_COLUMNS"]

#: the accepted conditions: quantity -> its comparison
CONDITIONS = {"min_clearance_margin": ">=", "max_sway": "<="}
#: the columns of a trial after the key's own (the CSV's header starts with the key)
CSV_COLUMNS = ("min_clearance_margin", "depth", "axis", "max_sway", "margin", "holds", "error")
#: interior points run before refining: the cheap test of monotonicity
N_INTERIOR = 3
#: how many times a default range is widened, 4 times each, toward where the answer lies
#: (when the condition holds, or fails, at every trial): at most v/1024 to 1024 v
N_WIDEN = 4
#: the most trials one query runs (a bisection to 1e-12 of its range takes about 40)
MAX_TRIALS = 200


class _Stopped(Exception):
    """A trial failed with an error: the search ends (a failed run says nothing of the
    condition, so it can neither close a bracket nor be stepped over)."""

    def __init__(self, trial: Trial) -> None:
        super().__init__(trial.error)
        self.trial = trial
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBERS = re.compile(_NUMBER)
_CONDITION = re.compile(rf"\s*(?P<q>\w+)\s*(?P<op>[<>]=)\s*(?P<x>{_NUMBER})\s*")


@dataclass(frozen=True)
class Condition:
    """``min_clearance_margin >= threshold`` or ``max_sway <= threshold`` [m]."""

    quantity: str
    threshold: float

    def __str__(self) -> str:
        return f"{self.quantity} {CONDITIONS[self.quantity]} {self.threshold:g}"

    def margin(self, min_clearance_margin: float, max_sway: float) -> float:
        """[m] ``g``: how far the condition holds (>= 0) or fails (< 0)."""
        if self.quantity == "min_clearance_margin":
            return min_clearance_margin - self.threshold
        return self.threshold - max_sway

    def value(self, trial: Trial) -> float:
        """[m] the condition's quantity in ``trial``."""
        return getattr(trial, self.quantity)


def parse_condition(text: str | Condition, who: str = "`condition`") -> Condition:
    """A :class:`Condition` from ``"min_clearance_margin >= 0"`` or ``"max_sway <= 0.1"``
    (X in metres, whitespace free)."""
    if isinstance(text, Condition):
        return text
    m = _CONDITION.fullmatch(str(text))
    if m is None or CONDITIONS.get(m["q"]) != m["op"] or not math.isfinite(float(m["x"])):
        raise ParameterError(
            f"{who} = {str(text)!r} is not a condition hoistsim checks; write "
            "\"min_clearance_margin >= X\" or \"max_sway <= X\" with X in metres, e.g. "
            "\"min_clearance_margin >= 0\"")
    return Condition(m["q"], float(m["x"]))


@dataclass(frozen=True)
class Trial:
    """One clearance check of the search, with the key at ``value`` [its unit].

    ``min_clearance_margin`` [m] the least margin, at ``depth`` [m] on ``axis`` ("x"/"y");
    ``max_sway`` [m] the largest resultant sway over the depths; ``margin`` [m] the
    condition's ``g``; ``holds`` whether ``g >= 0``; ``error`` the message of a run that
    failed (its numbers NaN, ``holds`` False), else "".
    """

    value: float
    min_clearance_margin: float
    depth: float
    axis: str
    max_sway: float
    margin: float
    holds: bool
    error: str = ""


@dataclass(frozen=True)
class DesignResult:
    """The answer of :func:`design`.

    Attributes
    ----------
    key : str
    unit : str
        The key's SI unit.
    integer : bool
        Whether the key takes whole numbers (an integer search).
    condition : Condition
    largest : bool
        Whether the greatest value was asked for (else the least).
    value : float or None
        The answer [unit]: the value on the holding side of ``bracket``; None when no trial
        holds.
    holds_everywhere : bool
        Every trial holds (the answer is then the end of the range).
    bracket : (float, float)
        The final bracket [unit]: the answer and its failing neighbour (both the answer
        when no bracket was refined; the range when nothing holds).
    bounds : (float, float)
        The range searched [unit].
    tol : float
        The tolerance [unit].
    trials : tuple of Trial
        Every run, in the order run.
    sign_changes : tuple of (float, float)
        Each pair of neighbouring trials (sorted by value) between which the condition
        changes from failing to holding or back; more than one: not monotone.
    message : str
        One line: the answer, or why there is none.
    failed : str
        The error of the run that ended the search ("" when none failed; then ``value`` is
        None and the message says at which value it failed).
    warnings : tuple of str
        A margin not monotone in the key, the runs' own warnings: each kind once (the
        first trial's words, with how many trials said the like when more than one).
    """

    key: str
    unit: str
    integer: bool
    condition: Condition
    largest: bool
    value: float | None
    holds_everywhere: bool
    bracket: tuple[float, float]
    bounds: tuple[float, float]
    tol: float
    trials: tuple[Trial, ...]
    sign_changes: tuple[tuple[float, float], ...]
    message: str
    warnings: tuple[str, ...] = ()
    failed: str = ""

    @property
    def monotone(self) -> bool:
        """Whether the condition changes at most once over the trials."""
        return len(self.sign_changes) <= 1

    def shown(self, v: float, toward: int = 0) -> str:
        """A value of the key as the messages write it (to a tenth of the tolerance;
        ``toward`` +1/-1: rounded up/down)."""
        return shown(self, v, toward)

    def closest(self) -> Trial | None:
        """The trial that comes closest to holding (largest ``margin``), None if all
        failed with an error."""
        ok = [t for t in self.trials if not t.error]
        return max(ok, key=lambda t: t.margin) if ok else None

    def columns(self) -> dict[str, list]:
        """The CSV's columns: the key's values, then :data:`CSV_COLUMNS`, one row a trial."""
        out = {self.key: [t.value for t in self.trials]}
        out.update({c: [getattr(t, c) for t in self.trials] for c in CSV_COLUMNS})
        return out

    def to_xarray(self):
        """An ``xarray.Dataset`` on the ``trial`` dimension (in the order run)."""
        import xarray as xr

        cols = self.columns()
        meta = {"min_clearance_margin": ("m", "least clearance margin over depths"),
                "depth": ("m", "depth of the least margin"),
                "axis": ("1", "axis of the least margin"),
                "max_sway": ("m", "largest resultant sway over depths"),
                "margin": ("m", f"margin of the condition {self.condition} (>= 0: holds)"),
                "holds": ("1", "1 when the condition holds"),
                "error": ("1", "error message of a failed run (empty: it ran)")}
        data = {"value": ("trial", np.asarray(cols[self.key], dtype=float),
                          {"units": self.unit, "long_name": self.key})}
        for name, (units, long) in meta.items():
            v = np.asarray(cols[name], dtype=np.int8 if name == "holds" else None)
            data[name] = ("trial", v.astype(str) if name in ("axis", "error") else v,
                          {"units": units, "long_name": long})
        nan = math.nan
        attrs = {"key": self.key, "key_units": self.unit, "condition": str(self.condition),
                 "query": "largest" if self.largest else "least",
                 "value": nan if self.value is None else self.value,
                 "holds_everywhere": int(self.holds_everywhere),
                 "bracket_lo": self.bracket[0], "bracket_hi": self.bracket[1],
                 "range_lo": self.bounds[0], "range_hi": self.bounds[1], "tol": self.tol,
                 "sign_changes": "; ".join(f"{a:g}..{b:g}" for a, b in self.sign_changes),
                 "message": self.message, "warnings": " | ".join(self.warnings)}
        return xr.Dataset(data, coords={"trial": np.arange(len(self.trials))}, attrs=attrs)

    def plot(self, path=None, ax=None):
        """The condition's quantity against the key for every trial, the threshold, the
        answer and the bracket (:func:`hoistsim.app.plots.design_drawing`)."""
        from ..app.plots import design_drawing

        return design_drawing(self, path=path, ax=ax)


def measure(case: Case) -> tuple[float, float, str, float, tuple[str, ...]]:
    """One clearance check of ``case``: ``(min_clearance_margin [m], its depth [m], its axis,
    max_sway [m], the check's warnings)``; of a pair, the least of its three checks (the
    axis names which, docs/pair.md §4) and the larger of the two conveyances' sways."""
    from .clearance import clearance

    check = clearance(case, progress=False)
    w = check.worst
    axis = w.axis if check.partner is None else f"{w.axis} ({w.what})"
    return w.margin, w.depth, axis, check.max_sway, check.warnings


class _Search:
    """The trials of one query: each value run once, in the order asked."""

    def __init__(self, knob: CaseKey, condition: Condition, options: dict,
                 progress: bool) -> None:
        self.knob, self.condition, self.options, self.progress = knob, condition, options, \
            progress
        self.trials: list[Trial] = []
        self.seen: dict[float, Trial] = {}
        self.warnings: dict[str, list[str]] = {}  # a warning's words without numbers -> all

    def case(self, value: float) -> Case:
        """The case at ``value``, with the query's ``[solver]`` options."""
        c = self.knob.make(value)
        if self.options:
            c = c.replace(solver=c.solver.replace(**self.options))
        return c

    def run(self, value: float, strict: bool = False, tolerate: bool = False) -> Trial:
        """The trial at ``value`` (run now, or the earlier one).  A run that fails is a
        trial carrying its message, and ends the search (:class:`_Stopped`) unless
        ``tolerate``; ``strict``: a refusal of the case is raised as it is."""
        value = float(round(value)) if self.knob.integer else float(value)
        if value in self.seen:
            return self.seen[value]
        if len(self.trials) >= MAX_TRIALS:
            raise ParameterError(f"`tol`: the search ran {MAX_TRIALS} trials without "
                                 "narrowing its bracket to the tolerance; give a larger tol")
        try:
            margin, depth, axis, sway, notes = measure(self.case(value))
            g = self.condition.margin(margin, sway)
            trial = Trial(value, margin, depth, axis, sway, g, bool(g >= 0.0))
            for note in notes:
                self.warnings.setdefault(_NUMBERS.sub("#", note), []).append(note)
        except (HoistsimError, ArithmeticError) as err:
            if strict and isinstance(err, ParameterError):
                raise
            nan = math.nan
            trial = Trial(value, nan, nan, "", nan, nan, False, f"{type(err).__name__}: {err}")
        self.trials.append(trial)
        self.seen[value] = trial
        if self.progress:
            self._report(trial)
        if trial.error and not tolerate:
            raise _Stopped(trial)
        return trial

    def _report(self, t: Trial) -> None:
        k = self.knob
        unit = "" if k.unit == "1" else f" {k.unit}"
        head = f"trial {len(self.trials)}: {k.key} = {t.value:.6g}{unit}"
        tail = (f"failed ({t.error})" if t.error else
                f"margin {1e3 * t.margin:.4g} mm ({'holds' if t.holds else 'fails'})")
        print(f"{head} \u2192 {tail}", file=sys.stderr, flush=True)

    def g(self, value: float) -> float:
        """The condition's margin at ``value`` [m] (a failed run ends the search)."""
        return self.run(value).margin

    def sorted(self, lo: float = -math.inf, hi: float = math.inf) -> list[Trial]:
        """The trials that ran (no error) with values in ``[lo, hi]``, by value."""
        return sorted((t for t in self.trials if lo <= t.value <= hi and not t.error),
                      key=lambda t: t.value)

    def changes(self) -> list[tuple[float, float]]:
        pts = self.sorted()
        return [(p.value, q.value) for p, q in zip(pts, pts[1:], strict=False)
                if p.holds != q.holds]

    def bracket(self, a: float, b: float, largest: bool) -> tuple[float, float]:
        """The tightest pair of neighbouring trials in ``[a, b]`` across which the
        condition starts to hold (least) or stops holding (largest)."""
        pts = self.sorted(a, b)
        flags = [t.holds for t in pts]
        j = len(flags) - 1 - flags[::-1].index(True) if largest else flags.index(True)
        return ((pts[j].value, pts[j + 1].value) if largest
                else (pts[j - 1].value, pts[j].value))


def design(case: Case, key: str, condition: str | Condition,
           bounds: tuple[float, float] | None = None, *, tol: float | None = None,
           largest: bool = False, progress: bool | None = None,
           **solver_options) -> DesignResult:
    """The least (or, ``largest``, the greatest) value of ``key`` for which ``condition``
    holds, to ``tol`` (docs/design.md).

    Parameters
    ----------
    case : Case
        A case read from a case file (:func:`hoistsim.load_case`), with a ``[shaft]`` table.
    key : str
        A numeric case-file key the case sets: ``guides.T0`` [N], ``guides.count`` (whole:
        an integer search), ``motion.v_max`` [m/s], ``system.m1`` [kg], ``loads[0].peak``
        [N], ``shaft.clearance_x`` [m], ...
    condition : str or Condition
        ``"min_clearance_margin >= X"`` or ``"max_sway <= X"``, X in metres.
    bounds : (float, float), optional
        The range searched, ``lo < hi`` [the key's unit]; by default ``(v/4, 4 v)`` around
        the case's own value ``v`` (``(4 v, v/4)`` for a negative one; ``(1, 4 v)`` for a
        whole-number key), widened (for a positive key) by 4 at a time, up to
        :data:`N_WIDEN` times, toward the answer while the condition holds or fails at
        every trial.
    tol : float, optional
        The tolerance [the key's unit]: the final bracket is at most this wide; by default
        1e-3 of the range (1 for a whole-number key, where it must be >= 1).
    largest : bool
        The greatest holding value instead of the least.
    progress : bool or None
        One line on stderr per trial (None: only on a terminal).
    **solver_options
        ``[solver]`` keys for every run (``modes``, ``dt``, ``method``, ``rtol``…).

    Returns
    -------
    DesignResult
        Its ``value`` satisfies the condition (None when no trial does); every run is a
        trial.

    Raises
    ------
    ParameterError
        For a key the case does not set or that is not one number, a condition not of the
        two forms, bounds not ``lo < hi`` or that the case refuses, a tolerance not > 0.
    """
    if str(key).split(".")[0] in ("solver", "output"):
        raise ParameterError(
            f"`key` = {key!r} is a setting of the computation, not of the hoist: the answer "
            "would be one of numerics, not of design; vary what is built or run, e.g. "
            "guides.T0, guides.count, motion.v_max, system.m1, loads[0].peak, "
            "shaft.clearance_x")
    knob = case.case_key(key, "`key`")
    cond = parse_condition(condition)
    lo, hi = _bounds(knob, bounds)
    step = _tolerance(knob, tol, lo, hi)
    bad = sorted(set(solver_options) - set(case.solver.keys()))
    if bad:
        raise ParameterError(f"`{bad[0]}` is not a [solver] key; give [solver] keys such as "
                             "modes, dt, method, rtol")
    if not isinstance(largest, bool | np.bool_):
        raise ParameterError(f"`largest` = {largest!r} must be True or False")
    if progress is None:
        progress = sys.stderr.isatty()
    search = _Search(knob, cond, dict(solver_options), bool(progress))
    try:
        _run_ends(search, lo, hi)
        for v in _interior(lo, hi, knob.integer):
            search.run(v)
        if bounds is None:  # the default range, not the user's: widen it toward the answer
            lo, hi = _widen(search, lo, hi, bool(largest))
            if tol is None:
                step = _tolerance(knob, None, *_scale_of(search, lo, hi, bool(largest)))
        return _answer(search, (lo, hi), step, bool(largest))
    except _Stopped as stop:
        return _failed(search, (lo, hi), step, bool(largest), stop.trial)


def _scale_of(search: _Search, lo: float, hi: float,
              largest: bool) -> tuple[float, float]:
    """A widened default range's ``(lo, hi)`` for its default tolerance: the sign change
    that answers the query (1e-3 of that, not of the whole widened range), else the
    range."""
    changes = search.changes()
    return (changes[-1] if largest else changes[0]) if changes else (lo, hi)


def _failed(search: _Search, bounds, tol: float, largest: bool, trial: Trial) -> DesignResult:
    """The result of a search that a failed run ended: no answer, and why."""
    k = search.knob
    unit = "" if k.unit == "1" else f" {k.unit}"
    message = (f"the clearance check at {k.key} = {trial.value:.6g}{unit} failed "
               f"({trial.error}): no answer, since a failed run says nothing of "
               f"{search.condition}; the {len(search.trials)} trials are in the output")
    return DesignResult(
        key=k.key, unit=k.unit, integer=k.integer, condition=search.condition,
        largest=largest, value=None, holds_everywhere=False, bracket=bounds, bounds=bounds,
        tol=tol, trials=tuple(search.trials), sign_changes=tuple(search.changes()),
        message=message, warnings=tuple(w[0] for w in search.warnings.values()),
        failed=trial.error)


def _widen(search: _Search, lo: float, hi: float, largest: bool) -> tuple[float, float]:
    """Widen a default range ``0 < lo < hi`` by 4 at the end where the answer lies, while
    the condition holds (least: lower; largest: higher) or fails (least: higher; largest:
    lower) at every trial, at most :data:`N_WIDEN` times, until a value the case refuses."""
    for _ in range(N_WIDEN):
        flags = [t.holds for t in search.sorted(lo, hi)]
        if any(flags) and not all(flags) or lo <= 0.0:
            break
        down = all(flags) != largest  # least and all hold, or largest and none holds
        new = lo / 4.0 if down else hi * 4.0
        if search.knob.integer:
            new = float(math.floor(new) if down else math.ceil(new))
            if new < 1.0 or new == lo:
                break
        try:
            trial = search.run(new, strict=True, tolerate=True)
        except ParameterError:  # a value the case refuses: the range ends here
            break
        if trial.error:  # a run that fails there: the range ends short of it
            break
        lo, hi = (new, hi) if down else (lo, new)
    return lo, hi


def _run_ends(search: _Search, lo: float, hi: float) -> None:
    """Both ends of the range: a value the case refuses is a refusal of ``bounds``."""
    k = search.knob
    for end in (lo, hi):
        try:
            search.case(end)  # both ends are built before the first run
        except ParameterError as err:
            raise _bad_end(k, lo, hi, end, err) from None
    for end in (lo, hi):
        try:
            search.run(end, strict=True)
        except ParameterError as err:
            raise _bad_end(k, lo, hi, end, err) from None


def _bad_end(k: CaseKey, lo: float, hi: float, end: float, err: Exception) -> ParameterError:
    return ParameterError(f"`bounds` = ({lo:g}, {hi:g}): {k.key} = {end:g} {k.unit} is "
                          f"refused ({err}); give a range of values the case takes")


def _bounds(knob: CaseKey, bounds) -> tuple[float, float]:
    """``(lo, hi)`` [the key's unit]: the given range, checked, or the default around the
    case's own value."""
    v, u = knob.value, knob.unit
    if bounds is None:
        if knob.integer and v >= 1:
            return 1.0, 4.0 * v
        if v == 0.0 or knob.integer:
            raise ParameterError(f"`bounds`: {knob.key} = {v:g} {u} in the case gives no "
                                 "default range around it; give bounds (lo, hi)")
        return (v / 4.0, 4.0 * v) if v > 0 else (4.0 * v, v / 4.0)
    try:
        lo, hi = (float(x) for x in bounds)
    except (TypeError, ValueError):
        raise ParameterError(f"`bounds` = {bounds!r} must be two numbers (lo, hi) [{u}]") \
            from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
        raise ParameterError(f"`bounds` = ({lo:g}, {hi:g}) must be finite with lo < hi [{u}]; "
                             "give the smaller value first")
    if knob.integer and not (lo.is_integer() and hi.is_integer()):
        raise ParameterError(f"`bounds` = ({lo:g}, {hi:g}): {knob.key} takes whole numbers; "
                             "give whole ends")
    return lo, hi


def _tolerance(knob: CaseKey, tol, lo: float, hi: float) -> float:
    """The tolerance [the key's unit], checked (whole and >= 1 for a whole-number key)."""
    if tol is None:
        return 1.0 if knob.integer else 1e-3 * (hi - lo)
    try:
        t = float(tol)
    except (TypeError, ValueError):
        t = math.nan
    if isinstance(tol, bool) or not (math.isfinite(t) and t > 0.0):
        raise ParameterError(f"`tol` = {tol!r} must be a positive, finite width [{knob.unit}], "
                             f"e.g. {1e-3 * (hi - lo):.3g}")
    if knob.integer:
        if t < 1.0:
            raise ParameterError(f"`tol` = {tol!r}: {knob.key} takes whole numbers, so the "
                                 "tolerance is at least 1")
        t = float(math.floor(t))
    if t >= hi - lo:
        raise ParameterError(f"`tol` = {tol!r} is not below the width of the range "
                             f"({lo:g} to {hi:g} {knob.unit}): it would answer nothing; give "
                             f"a tol well below {hi - lo:g}")
    finest = 1e3 * np.finfo(float).eps * max(abs(lo), abs(hi))
    if t < finest:
        raise ParameterError(f"`tol` = {tol!r} is below what floating point resolves at "
                             f"{max(abs(lo), abs(hi)):g} {knob.unit}; give a tol of at least "
                             f"{finest:.3g}")
    return t


def _interior(lo: float, hi: float, integer: bool) -> list[float]:
    """The interior points of the monotonicity test, evenly spaced (whole for an integer
    key, without repeats or the ends)."""
    pts = np.linspace(lo, hi, N_INTERIOR + 2)[1:-1]
    if integer:
        pts = np.unique(np.round(pts))
        pts = pts[(pts > lo) & (pts < hi)]
    return [float(p) for p in pts]


def _refine(search: _Search, a: float, b: float, tol: float,
            largest: bool) -> tuple[float, float]:
    """Narrow the sign change between trials ``a < b`` to at most ``tol``: Brent's method on
    a real key (superlinear on a smooth margin), then bisection for whatever is left (and
    on a whole-number key); returns the final bracket."""
    if not search.knob.integer:
        from scipy.optimize import brentq

        try:
            brentq(search.g, a, b, xtol=tol, rtol=4.0 * np.finfo(float).eps, maxiter=200)
        except (RuntimeError, ValueError):  # bisection below finishes it
            pass
    while True:
        p, q = search.bracket(a, b, largest)
        mid = math.floor((p + q) / 2.0) if search.knob.integer else 0.5 * (p + q)
        if q - p <= tol or not p < mid < q:  # (not inside: neighbouring numbers)
            return p, q
        search.run(mid)


def _answer(search: _Search, bounds: tuple[float, float], tol: float,
            largest: bool) -> DesignResult:
    """Refine the sign change that answers the query and say what was found."""
    lo, hi = bounds
    flags = [t.holds for t in search.sorted()]
    if not any(flags):
        value, bracket = None, bounds
    elif flags[-1 if largest else 0]:  # the end asked for holds: it is the answer
        value = hi if largest else lo
        bracket = (value, value)
    else:
        changes = search.changes()
        a, b = changes[-1] if largest else changes[0]
        bracket = _refine(search, a, b, tol, largest)
        value = bracket[0] if largest else bracket[1]
    result = DesignResult(
        key=search.knob.key, unit=search.knob.unit, integer=search.knob.integer,
        condition=search.condition, largest=largest, value=value,
        holds_everywhere=all(flags), bracket=bracket, bounds=bounds, tol=tol,
        trials=tuple(search.trials), sign_changes=tuple(search.changes()), message="")
    said = tuple(like[0] + (f" (and {len(like) - 1} more trials like it)" if len(like) > 1
                            else "") for like in search.warnings.values())
    notes = _monotone_note(result) + said
    return _replace(result, message=_message(result), warnings=notes)


def _replace(result: DesignResult, **changes) -> DesignResult:
    import dataclasses

    return dataclasses.replace(result, **changes)


def shown(result: DesignResult, v: float, toward: int = 0) -> str:
    """A value of the key, to the digits that resolve a tenth of the tolerance; ``toward``
    +1 (-1) rounds up (down) to them, into the holding side of an answer."""
    if result.integer:
        return str(int(v))
    scale = max(abs(v), abs(result.bounds[0]), abs(result.bounds[1]), result.tol)
    place = math.floor(math.log10(result.tol)) - 1
    if v != 0.0:  # never coarser than 3 digits of the value itself
        place = min(place, math.floor(math.log10(abs(v))) - 2)
    digits = min(max(int(math.floor(math.log10(scale))) - place + 1, 3), 15)
    if toward:
        q = round(v * 10.0 ** -place, 6)
        v = (math.ceil(q) if toward > 0 else math.floor(q)) * 10.0 ** place
    if not 1e-4 <= scale < 1e15:
        return f"{v:.{digits}g}"
    text = f"{v:.{max(-place, 0)}f}"  # fixed point: 50000, not 5e+04
    return text.rstrip("0").rstrip(".") if "." in text else text


def _message(r: DesignResult) -> str:
    """The one line of the answer (or of its absence)."""
    k, u, n = r.key, r.unit, len(r.trials)
    runs = f"{n} run{'s' * (n != 1)}"
    unit = "" if u == "1" else f" {u}"
    span = f"{shown(r, r.bounds[0])}\u2026{shown(r, r.bounds[1])}{unit}"
    if r.value is None:
        c = r.closest()
        if c is None:
            return f"no {k} in {span} keeps {r.condition}: every run failed ({runs})"
        where = ("the lower end" if c.value == r.bounds[0] else
                 "the upper end" if c.value == r.bounds[1] else "an interior trial")
        return (f"no {k} in {span} keeps {r.condition}: closest at {where}, {k} = "
                f"{shown(r, c.value)}{unit}, short by {-1e3 * c.margin:.4g} mm ({runs})")
    answer = shown(r, r.value, -1 if r.largest else 1)  # printed on the holding side
    head = f"{'greatest' if r.largest else 'least'} {k} = {answer}{unit} keeping {r.condition}"
    if r.holds_everywhere:
        side, which = ("above", "greatest") if r.largest else ("below", "least")
        return (f"{head} (the whole range {span} holds, {runs}): the {which} value may lie "
                f"{side} it; search `bounds` that reach further {side}")
    if r.bracket[0] == r.bracket[1]:
        return f"{head} (the end of the range {span} holds, {runs})"
    outward = f"{shown(r, r.bracket[0], -1)}\u2026{shown(r, r.bracket[1], 1)}"
    return f"{head} (bracket {outward}, {runs})"


def _monotone_note(r: DesignResult) -> tuple[str, ...]:
    """The warning of a margin that is not monotone in the key over the range."""
    if r.monotone:
        return ()
    pairs = ", ".join(f"{shown(r, a)}\u2026{shown(r, b)}" for a, b in r.sign_changes)
    which = "greatest" if r.largest else "least"
    return (f"the margin of {r.condition} is not monotone in {r.key} over "
            f"{shown(r, r.bounds[0])}\u2026{shown(r, r.bounds[1])} {r.unit}: the condition "
            f"changes {len(r.sign_changes)} times, between {pairs}; the answer is the {which} "
            "value that holds",)
