"""``method = "auto"``: the modal solver, handed to the direct one where the modal basis
cannot meet ``solver.rtol`` (docs/theory.md §11.3).

The modal solver is fast and, on most hoists, converges quickly in its modes; where the
conveyance nears the guide anchors, on a light conveyance or a deep hoist to a short rope,
its truncation converges like n^-2 and ``modes = "auto"`` says it would need more than
:data:`~hoistsim.solvers.settings.MAX_AUTO_MODES` modes.  Then the answer comes from the
direct solver (spectral elements on ξ = x/l), whose own estimate is the difference to the
same run on fewer elements (:func:`hoistsim.solvers.direct.discretisation_estimate`):

1. the modal run of ``modes = "auto"``; its truncation estimate within ``rtol``: done;
2. the direct solver on ``solver.elements`` (default 16), estimated from 2/3 of them;
   within ``rtol``, or ``elements`` given: done;
3. else 1.5 × the elements, estimated from the run before, up to
   :data:`MAX_AUTO_ELEMENTS`.

The run with the smaller estimate is the answer; the attribute ``solver_method_choice``
says what was done.

Step 1 is left out where its outcome is known (:func:`handover_predicted`): a motion that
takes the conveyance to (or from) a guide anchor, where the guide ropes pin it (``w = 0``), with
``rtol <= PINNED_RTOL``.  There the modal truncation converges like n^-1.5 (the paper's
case: 8.4e-3 on 20 modes, 1.25e-3 on 60 against a converged direct solution,
docs/verification.md §7), so no basis of at most ``MAX_AUTO_MODES`` meets such an
``rtol``.  Should the direct solver then not meet ``rtol`` either, the modal run is made
after all and the two compared as above.

With ``solver.modes`` given, or the printed formulation, ``"auto"`` is the modal solver
alone (its estimates still warn).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .accuracy import largest_truncation as _estimate

__all__ = ["choose_method", "direct_runs", "DirectRuns", "direct_settings", "modal_settings",
           "handover_predicted",
           "MAX_AUTO_ELEMENTS", "PINNED_RTOL"]

#: the most elements ``method = "auto"`` grows the direct solver to (16 → 24 → 36)
MAX_AUTO_ELEMENTS = 36
#: the factor of safety on the discretisation estimates of a sequence of direct runs whose
#: estimates do not fall with the elements (pre-asymptotic: the rate they assume does not
#: hold yet): Roache's factor for a study on two meshes.  Measured on a 4.4 kg conveyance
#: lowered to the anchors of a 2,150 m shaft at 14 m/s under 11 rad/s (16 → 24 → 36
#: elements: 8.4e-4, 2.4e-3, 1.1e-3 stated against 2.2e-3, 1.6e-3, 1.7e-3 true)
SAFETY = 3.0
#: the loosest ``rtol`` at which a motion to a guide anchor goes to the direct solver
#: without a modal run first (50 modes at n^-1.5 from 1.25e-3 on 60: about 1.6e-3)
PINNED_RTOL = 1e-3
#: what ``solver_method_choice`` says of a modal run left out
PREDICTED = ("modal not run: predicted not to meet rtol, the conveyance reaching a guide "
             "anchor")


def handover_predicted(hoist, lengths, rtol: float) -> bool:
    """Whether ``method = "auto"`` hands a run over to the direct solver whatever its modal
    run says: the rope ``lengths`` [m] travel to (or from) an anchor where the guide ropes
    pin the conveyance — their compliance ``w`` is zero there (``l = L``, no series
    compliance, not rail guided) and not everywhere: the stiffening spring makes the short
    waves no basis carries; a conveyance that stands pinned has none — and
    ``rtol <= PINNED_RTOL``."""
    if rtol > PINNED_RTOL or hoist.rail:
        return False
    with np.errstate(all="ignore"):
        w = hoist.guide_compliance(np.asarray(lengths, dtype=float))
    pinned = w <= 1e-9 * np.max(w)  # zero but for round-off in the last length (1e-19 m/N)
    return bool(np.any(pinned) and not np.all(pinned))


def _said(est: float | None) -> str:
    return "not estimated" if est is None else f"{est:.2g}"


def _against(previous, axes, e: int, m: int):
    """``axes`` on ``e`` elements with their estimates from the ``previous`` run on ``m``."""
    from ..solvers.direct.solver import discretisation_estimate

    out = []
    for a, b in zip(axes, previous, strict=True):
        if a is None:
            out.append(None)
            continue
        kin, model, traj = a
        Y = model.mass_displacement(traj)
        Y_m = b[1].mass_displacement(b[2])
        est = replace(discretisation_estimate(traj, Y, Y_m, e, m),
                      truncation_terms=b[1].energy_terms(b[2]), truncation_of_coarse=False)
        out.append((kin, model, est))
    return tuple(out)


def _inflated(axes, factor: float):
    """``axes`` with their discretisation estimates (of the sway and of the energy) times
    ``factor``."""
    return tuple(None if a is None else
                 (a[0], a[1], replace(a[2], truncation=factor * a[2].truncation,
                                      truncation_safety=factor))
                 for a in axes)


def _own(name: str) -> tuple[str, ...]:
    """The ``[solver]`` options of solver ``name``."""
    from .._schema import keys_of
    from ..solvers import options_of

    return tuple(keys_of(options_of(name)))


def modal_settings(settings):
    """The settings of the modal run that ``method = "auto"`` starts with (the direct
    solver's options wait for a hand-over)."""
    return settings.derive(method="modal", **dict.fromkeys(_own("direct")))


def direct_settings(settings, elements: int, asked):
    """``settings`` of a modal run turned into the direct solver's on ``elements`` (the
    order and mesh as ``asked``)."""
    own = {k: getattr(asked, k) for k in _own("direct")} | {"elements": elements}
    return settings.derive(method="direct", **dict.fromkeys(_own("modal")), **own)


def choose_method(hoist, settings, first, modes_auto: bool, solve: Callable, asked=None,
                  direct: DirectRuns | None = None):
    """Run ``method = "auto"`` to its end.

    Parameters
    ----------
    hoist : Hoist
    settings : SolverSettings
        The settings of the modal run ``first``.
    first : tuple (x, y) or None
        The modal run's axes, each ``(kin, model, trajectory)`` (y None when unloaded);
        None when the hand-over is predicted (:func:`handover_predicted`).
    modes_auto : bool
        Whether ``modes = "auto"`` chose the modal basis (only then is it handed over).
    solve : callable
        ``solve(name, settings, estimate) -> (x, y)``: the run of solver ``name`` on
        ``settings`` (``estimate=False``: without its own run on fewer elements).
    asked : SolverSettings, optional
        The settings as given (``method = "auto"``), for ``elements`` and ``order``.

    Returns
    -------
    axes : tuple (x, y)
    name : str
        The solver of the answer, ``"modal"`` or ``"direct"``.
    settings : SolverSettings
        The settings of the answer (``elements`` the number the direct solver used).
    note : str
        What ``"auto"`` did (the NetCDF attribute ``solver_method_choice``).
    tried : tuple of int
        The element counts of the direct runs tried (empty: no hand-over was tried).

    direct : DirectRuns, optional
        The direct runs already made (a prediction that did not hold): not made again.

    Returns the :class:`DirectRuns` instead when ``first`` is None and the direct solver
    does not meet ``rtol``: the modal run decides (the caller runs it and calls again with
    them).
    """
    rtol, asked = settings.rtol, asked or settings
    if not modes_auto or settings.formulation == "paper":
        why = "solver.modes given" if not modes_auto else "the printed formulation"
        return first, "modal", settings, f'"auto": modal ({why})', ()
    modal = math.inf if first is None else _estimate(hoist, first)
    if modal is None or modal <= rtol:
        unused = " and ".join(f"solver.{k} not used" for k in ("elements", "order", "mesh")
                              if getattr(asked, k) is not None)
        return first, "modal", settings, '"auto": modal' + (f" ({unused})" if unused else ""), ()
    if direct is None:
        direct = direct_runs(hoist, settings, solve, asked)
        if first is None and (direct.best[2] is None or direct.best[2] > rtol):
            return direct  # the prediction did not hold: the modal run decides
    (axes, s, est), tried = direct.best, direct.tried
    story = [PREDICTED if first is None else f"modal truncation {modal:.2g} over rtol",
             *direct.story]
    if est is None or est > modal:  # the direct solver did no better: keep the modal
        return first, "modal", settings, '"auto": modal (' + "; ".join(story) + ")", tried
    return axes, "direct", s, '"auto": direct (' + "; ".join(story) + ")", tried


@dataclass(frozen=True)
class DirectRuns:
    """The direct runs of a hand-over: the ``best`` ``(axes, settings, estimate)``, the
    element counts ``tried`` and what each gave (``story``)."""

    best: tuple
    tried: tuple[int, ...]
    story: tuple[str, ...]


def direct_runs(hoist, settings, solve: Callable, asked) -> DirectRuns:
    """Steps 2 and 3: the direct solver on ``solver.elements`` (default 16), then 1.5 times
    as many while over ``rtol``, up to :data:`MAX_AUTO_ELEMENTS`."""
    from ..solvers.direct.solver import ELEMENTS

    fixed = asked.elements is not None
    e = asked.elements or ELEMENTS
    s = direct_settings(settings, e, asked)
    axes = solve("direct", s, True)
    est = _estimate(hoist, axes)
    story = [f"direct on {e} elements: {_said(est)}"]
    runs, tried = [(axes, s, est)], [e]
    while (not fixed and est is not None and est > settings.rtol
           and math.ceil(1.5 * e) <= MAX_AUTO_ELEMENTS):
        m, e = e, math.ceil(1.5 * e)
        s_next = direct_settings(settings, e, asked)
        nxt = _against(axes, solve("direct", s_next, False), e, m)
        axes, s, est = nxt, s_next, _estimate(hoist, nxt)
        story.append(f"{e}: {_said(est)}")
        tried.append(e)
        runs.append((axes, s, est))
    said = [r[2] for r in runs]
    rose = None not in said and any(b > a for a, b in zip(said, said[1:], strict=False))
    if rose:
        # the estimates rose with the elements: the rate they assume does not hold yet
        runs = [(_inflated(a, SAFETY), s, SAFETY * est) for a, s, est in runs]
        story.append(f"the estimates do not fall with the elements: each stated x {SAFETY:g}")
    best = min(runs, key=lambda r: math.inf if r[2] is None else r[2])
    return DirectRuns(best, tuple(tried), tuple(story))
