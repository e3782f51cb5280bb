"""Two conveyances in one shaft: the partner of a balanced winder (``[partner]``,
docs/pair.md).

A double-drum or friction winder lowers one conveyance while it hoists the other:
``l1(t) + l2(t) = S`` (the *travel sum*), so that the partner's rope length, speed,
acceleration and jerk are ``S − l1``, ``−v1``, ``−a1``, ``−j1`` (:class:`Mirrored`,
docs/pair.md §1).  Each conveyance rides its own hoisting rope and guide ropes; laterally
the two are independent hoists, coupled only through the loads that act on both
(docs/pair.md §2).  The partner is therefore a :class:`~hoistsim.model.hoist.Hoist` of its
own on the mirrored motion; :class:`Partner` holds it with what the pair adds (the travel
sum, the conveyance heights, whether the head-sheave excitation reaches its rope).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import _validate as val
from .._schema import BOOLEAN, NUMBER, STRING, key
from ..errors import ParameterError
from .hoist import MAX_HEIGHT, Hoist
from .motion import MotionState

__all__ = ["Partner", "PartnerKeys", "Mirrored", "PARTNER_KINDS", "BREAKING_LENGTH",
           "MAX_HEIGHT", "check_rope_holds"]

#: what a ``partner.kind`` may be (the model is the same: a rigid mass on its guides)
PARTNER_KINDS = {"conveyance": "a second skip or cage", "counterweight":
                 "a rigid mass on its own guides"}
#: [m] the breaking length ``F_b / (ρ1 g)`` of the strongest steel hoisting rope (wire of
#: 2160 MPa, 7850 kg/m³, a fill and spinning loss of 15 %: 0.85 · 2160e6 / (7850 · 9.81) =
#: 23.8 km): no rope of linear density ρ1 holds more than ρ1 · BREAKING_LENGTH kg at rest
BREAKING_LENGTH = 25_000.0


def check_rope_holds(hoist: Hoist, longest: float, who: str = "system") -> None:
    """Refuse a conveyance heavier than its hoisting rope can hold at rest: the static load
    ``(m1 + ρ1 l) g`` at the longest rope ``longest`` [m] beyond the breaking force of the
    strongest steel rope of that weight, ``ρ1 g BREAKING_LENGTH`` (docs/pair.md §6)."""
    most = hoist.rho1 * (BREAKING_LENGTH - longest)
    if hoist.m1 > most:
        need = hoist.m1 / (BREAKING_LENGTH - longest) if longest < BREAKING_LENGTH else np.inf
        raise ParameterError(
            f"`{who}.m1` = {hoist.m1:g} kg is heavier than its hoisting rope can hold: "
            f"`{who}.rho1` = {hoist.rho1:g} kg/m breaks under {hoist.rho1 * BREAKING_LENGTH:g} "
            f"kg at rest even of the strongest steel (a breaking length of "
            f"{BREAKING_LENGTH / 1e3:g} km), and {hoist.rho1 * longest:g} kg of it hangs "
            f"at l = {longest:g} m; give a heavier rope (`{who}.rho1` >= {need:.4g} kg/m) "
            f"or a lighter conveyance (`{who}.m1` <= {max(most, 0.0):.4g} kg)")


@dataclass(frozen=True)
class Mirrored:
    """The partner's motion on a balanced winder: ``l2(t) = S − l1(t)`` (docs/pair.md §1).

    Parameters
    ----------
    first : motion
        The first conveyance's motion (any profile: ``t -> MotionState``).
    travel_sum : float
        ``S = l1 + l2`` [m].
    """

    first: Any
    travel_sum: float
    shape_key: ClassVar[str] = "partner.travel_sum"

    @property
    def kind(self) -> str:
        return f"mirrored {self.first.kind}"

    @property
    def duration_keys(self) -> tuple[str, ...]:
        return tuple(self.first.duration_keys)

    @property
    def duration(self) -> float:
        return float(self.first.duration)

    @property
    def l_start(self) -> float:
        return float(self.travel_sum - self.first.l_start)

    @property
    def l_end(self) -> float:
        return float(self.travel_sum - self.first.l_end)

    def breakpoints(self) -> np.ndarray:
        """The first motion's corners [s]: its own."""
        return self.first.breakpoints()

    def reversed(self) -> Mirrored:
        """The pair's motion run backwards: the mirror of the reversed first motion."""
        return Mirrored(self.first.reversed(), self.travel_sum)

    def __call__(self, t) -> MotionState:
        st = self.first(t)
        return MotionState(st.time, self.travel_sum - np.asarray(st.length), -np.asarray(
            st.velocity), -np.asarray(st.acceleration), -np.asarray(st.jerk))


@dataclass(frozen=True, kw_only=True)
class PartnerKeys:
    """The keys of the ``[partner]`` table (every one defaults to the first conveyance's
    value; ``[partner.guides]`` takes the keys of ``[guides]``)."""

    kind: str = key("conveyance", kind=STRING, help="the second conveyance, or a "
                    "counterweight (the same model)", choices=tuple(PARTNER_KINDS))
    m1: float | None = key(None, kind=NUMBER, bounds=(1e-6, 1e7),
            why="any conveyance (an elevator car of 500 kg to a 50 t skip)", unit="kg",
                           help="its mass (default: system.m1)")
    rho1: float | None = key(None, kind=NUMBER, bounds=(1e-9, 1e4),
            why="any hoisting rope", unit="kg/m",
                             help="its hoisting rope's linear density (default: system.rho1)")
    travel_sum: float | None = key(None, kind=NUMBER, bounds=(1e-3, 4e4),
            why="two ropes in any shaft", unit="m",
                                   help="S = l1 + l2 (default: motion.l_start + motion.l_end)")
    height: float | None = key(None, kind=NUMBER, bounds=(0.01, 100.0),
            why="any conveyance", unit="m",
                               help="its height, for the overlap window and the passing pulse "
                                    "(default: system.height)")
    excited: bool = key(False, kind=BOOLEAN,
                        help="the [excitation] of the head sheave acts on its rope too (one "
                             "friction-winder sheave)")
    guides: dict | None = key(None, kind="table of [guides] keys",
                              help="[partner.guides]: its own guide ropes, the keys of "
                                   "[guides] (default: the same as [guides])")


@dataclass(frozen=True, kw_only=True)
class Partner:
    """The second conveyance of a balanced pair.

    Parameters
    ----------
    hoist : Hoist
        Its own hoisting rope, mass and guide ropes (the shaft's ``L`` and ``g``).
    travel_sum : float
        ``S = l1 + l2`` [m].
    height : float
        Its height [m] (the first conveyance's is ``Hoist.height``).
    kind : {"conveyance", "counterweight"}
    excited : bool
        Whether the head-sheave excitation acts on its rope too.
    """

    hoist: Hoist
    travel_sum: float
    height: float
    kind: str = "conveyance"
    excited: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.hoist, Hoist):
            raise ParameterError("`partner.hoist` must be a Hoist")
        object.__setattr__(self, "travel_sum",
                           val.positive("partner.travel_sum", self.travel_sum, "m"))
        h = val.positive("partner.height", self.height, "m")
        if h > MAX_HEIGHT:
            raise ParameterError(f"`partner.height` = {h:g} m is taller than any conveyance "
                                 f"(at most {MAX_HEIGHT:g} m); give its height in metres")
        object.__setattr__(self, "height", h)
        if self.kind not in PARTNER_KINDS:
            raise ParameterError(f"`partner.kind` = {self.kind!r} is not known; use "
                                 + " or ".join(f'"{k}" ({d})' for k, d in PARTNER_KINDS.items()))
        if not isinstance(self.excited, bool):
            raise ParameterError(f"`partner.excited` = {self.excited!r} must be true or false")

    def motion(self, first_motion) -> Mirrored:
        """Its motion, the mirror of ``first_motion``: ``l2 = S − l1``."""
        return Mirrored(first_motion, self.travel_sum)

    def check(self, first: Hoist, first_motion) -> None:
        """Refuse a pair that cannot run: a partner the mirrored motion takes off its guides
        (or out of the shaft), a partner heavier than its rope can hold, guides of a
        different depth."""
        if self.hoist.L != first.L or self.hoist.g != first.g:
            raise ParameterError(
                f"the partner's guide ropes end at L = {self.hoist.L:g} m and g = "
                f"{self.hoist.g:g} m/s^2, the first conveyance's at L = {first.L:g} m and "
                f"g = {first.g:g}: one shaft has one depth and one gravity")
        T = float(first_motion.duration)
        t = np.unique(np.concatenate([np.linspace(0.0, T, 4001),
                                      np.asarray(first_motion.breakpoints(), float)]))
        l1 = np.asarray(first_motion(t).length, dtype=float)
        l2 = self.travel_sum - l1
        lo, hi = float(np.min(l2)), float(np.max(l2))
        if self.hoist.off_guides(np.array([lo, hi])).any():
            k = int(np.argmin(l2)) if self.hoist.off_guides(np.array([lo]))[0] else \
                int(np.argmax(l2))
            S = self.travel_sum
            ok_lo, ok_hi = float(np.max(l1)) + 1e-3, float(np.min(l1)) + first.L
            raise ParameterError(
                f"`partner.travel_sum` = {S:g} m leaves the partner off its guides: with "
                f"l2 = S - l1 its rope is {l2[k]:.6g} m long at t = {t[k]:.4g} s (l1 = "
                f"{l1[k]:.6g} m), outside 0 < l2 <= L = {first.L:g} m; use a travel sum "
                f"between {ok_lo:.6g} and {ok_hi:.6g} m (default motion.l_start + "
                "motion.l_end)")
        check_rope_holds(self.hoist, hi, "partner")
