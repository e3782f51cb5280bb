"""``hoistsim verify``: hoistsim's answers against exact ones, on the user's own install.

Every row (a :class:`~hoistsim.analysis.verify_rows.Check`) names its exact solution, the
quantity compared, the expected and computed values, the error and the tolerance; the
derivations are docs/verification.md §8.  The rows come from the functions of
:data:`SOURCES`, each ``(quick: bool) -> list[Check]``; another module's rows join the
table by one line there.

The exact sides are written here from the docs' formulas and the hoist's raw parameters
(ρ1, ρ2, m1, L, T0, g), not through hoistsim's own evaluation of them, so that a fault in
hoistsim's model shows as a failing row:

* frozen-length frequencies: the Bessel determinant (theory.md (3.4)) and its pinned limit,
  bracketed on a scan and refined by Brent's method;
* static sway under a force on the conveyance and a uniform rope load: loads.md (5.3), (5.4)
  and (5.5), reached by :func:`~hoistsim.analysis.simulation.simulate` under a smooth ramp;
* the energy balance identity on a loaded hoist (``EnergyHistory.balance_residual``);
* the paper's printed values that the model reproduces;
* a manufactured solution of the full model (moving rope, guide spring k_e(t), conveyance
  and guide mass, tension varying in x and t, a rope load and a conveyance force), with the
  observed orders of convergence in Δt (Newmark) and in modes (modal).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model.load_protocol import Load
from ..model.loads import Ramp
from .verify_moving import moving_string_checks, time_reversal_checks
from .verify_rows import Check

__all__ = [
    "SOURCES", "verify", "frequency_checks", "static_checks", "energy_checks",
    "paper_checks", "manufactured_checks", "SmoothRamp", "ManufacturedLoad", "ROUND_OFF",
    "TINY", "bessel_roots", "static_sway", "ramp_residual", "observed_order",
]

#: [-] the tolerance of a comparison of two double-precision evaluations of one exact
#: quantity (measured: 1e-15 to 4e-14, 5 to 150 ε)
ROUND_OFF = 1e-12
#: [-] the error below which a row counts as being at round-off: ROUND_OFF / 100, i.e. 45 ε
#: (a row's tolerance is within 100 × max(error, TINY))
TINY = ROUND_OFF / 100.0
#: the paper's hoist (Section 4): ρ1 [kg/m], ρ2 [kg/m], m1 [kg], L [m], T0 [N]
PAPER = dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)
#: the paper's downward motion: l 5 → 395 m, v_max 6 m/s, a_max 0.75 m/s² (trapezoidal)
PAPER_MOTION = (5.0, 395.0, 6.0, 0.75)


def _hoist(**changes):
    from ..model.hoist import Hoist

    return Hoist(**{**PAPER, **changes})


# ----------------------------------------------------------------------------
# the exact sides, from the raw parameters (docs/verification.md §8.1–8.2)
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Raw:
    """The parameters of a two-rope "paper"-law hoist, as the docs write them.

    Attributes
    ----------
    rho1, rho2 : float
        Hoisting-rope and guide-rope linear densities [kg/m].
    m1 : float
        Conveyance mass [kg].
    L : float
        Guide-rope length [m].
    T0 : float
        Preload of each guide rope [N].
    g : float
        Gravity [m/s²].
    """

    rho1: float
    rho2: float
    m1: float
    L: float
    T0: float
    g: float = 9.81

    @property
    def me(self) -> float:
        """Guide-rope mass of both ropes, (2/3) ρ2 L [kg] (theory.md §1)."""
        return 2.0 * self.rho2 * self.L / 3.0

    def kg(self, l):
        """Both guide ropes' stiffness 2 ke, Eq. (8) [N/m]."""
        l = np.asarray(l, dtype=float)
        return 2.0 * ((self.T0 + self.rho2 * self.g * self.L) / l + self.T0 / (self.L - l))

    def dkg(self, l):
        """d(2 ke)/dl [N/m²]."""
        l = np.asarray(l, dtype=float)
        return 2.0 * (-(self.T0 + self.rho2 * self.g * self.L) / l**2
                      + self.T0 / (self.L - l) ** 2)


def _raw(**changes) -> _Raw:
    return _Raw(**{**PAPER, **changes})


def _bessel_determinant(omega, p: _Raw, l: float, pinned: bool):
    """theory.md (3.4): ``J0(z0) R_Y − Y0(z0) R_J`` (pinned: ``J0(z0)Y0(z1) − Y0(z0)J0(z1)``)."""
    from scipy import special

    z0 = 2.0 * omega * math.sqrt((l + p.m1 / p.rho1) / p.g)
    z1 = 2.0 * omega * math.sqrt(p.m1 / (p.rho1 * p.g))
    if pinned:
        return special.j0(z0) * special.y0(z1) - special.y0(z0) * special.j0(z1)
    w = 1.0 / float(p.kg(l))
    k = 2.0 * p.m1 * omega**2 / z1
    end = 1.0 - (p.m1 + p.me) * omega**2 * w
    r_j = end * special.j0(z1) + w * k * special.j1(z1)
    r_y = end * special.y0(z1) + w * k * special.y1(z1)
    return special.j0(z0) * r_y - special.y0(z0) * r_j


def bessel_roots(p: _Raw, l: float, n: int, pinned: bool = False) -> np.ndarray:
    """The n lowest roots ω [rad/s] of the frozen hoist's frequency equation at length l [m].

    A scan of the determinant in steps of π c1/(50 l), c1 = sqrt(g m1/ρ1) the slowest wave
    speed (at the conveyance), 1/50 of the smallest asymptotic spacing of the roots, then
    Brent's method on each sign change (docs/verification.md §8.1).
    """
    from scipy import optimize

    c_top = math.sqrt(p.g * (p.m1 + p.rho1 * l) / p.rho1)
    step = math.pi * math.sqrt(p.g * p.m1 / p.rho1) / l / 50.0
    om = step * np.arange(1, int(60 * (n + 1) * c_top / math.sqrt(p.g * p.m1 / p.rho1)))
    d = _bessel_determinant(om, p, l, pinned)
    idx = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[:n]
    if idx.size < n:  # the scan reaches past ω_n (ω_n < n π c_top/l): a bug of this scan
        raise RuntimeError(f"the Bessel scan found {idx.size} of {n} roots at l = {l:g} m")
    return np.array([optimize.brentq(_bessel_determinant, om[i], om[i + 1],
                                     args=(p, l, pinned), xtol=1e-300, rtol=1e-15)
                     for i in idx])


def static_sway(p: _Raw, l: float, F: float, f: float, x=None):
    """The static sway [m] of a frozen hoist at rest under F [N] on the conveyance and a
    uniform f [N/m] on the rope, loads.md (5.3)–(5.5): at the conveyance, or at depths x [m]."""
    mu0 = p.m1 + p.rho1 * l
    lam_l = math.log1p(p.rho1 * l / p.m1)
    k_r = p.rho1 * p.g / lam_l
    Y = (F + f * (l / lam_l - p.m1 / p.rho1)) / (float(p.kg(l)) + k_r)
    if x is None:
        return Y
    x = np.asarray(x, dtype=float)
    lam = np.log(mu0 / (mu0 - p.rho1 * x))
    C = F + f * l - float(p.kg(l)) * Y
    return (C * lam - f / p.rho1 * (mu0 * lam - p.rho1 * x)) / (p.rho1 * p.g)


def _rel(expected, computed) -> float:
    return float(np.max(np.abs(np.asarray(computed) - np.asarray(expected)))
                 / np.max(np.abs(np.asarray(expected))))


def observed_order(sizes, errors) -> float:
    """The slope p of ``log error = p log size + c`` (least squares) [-]."""
    return float(np.polyfit(np.log(np.asarray(sizes, float)),
                            np.log(np.asarray(errors, float)), 1)[0])


# ----------------------------------------------------------------------------
# 1. frozen-length frequencies
# ----------------------------------------------------------------------------
def frequency_checks(quick: bool = False) -> list[Check]:
    """ω_1..ω_6 of the paper's hoist at l = 50, 200, 390 m: hoistsim's ``exact`` and
    ``numerical`` methods and the direct solver's frozen spectrum against the Bessel roots
    of :func:`bessel_roots`, cable-guided and rail-guided (pinned)."""
    import scipy.linalg

    from ..model.kinematics import Kinematics
    from ..solvers.direct.model import DirectModel
    from .frequencies import natural_frequencies

    h, p, n = _hoist(), _raw(), 6
    lengths = (50.0, 200.0, 390.0)
    exact = np.array([bessel_roots(p, l, n) for l in lengths])
    pinned = np.array([bessel_roots(p, l, n, pinned=True) for l in lengths])
    where = "l = 50, 200, 390 m, modes 1-6"

    def row(case, name, want, got, tol, quantity=where) -> Check:
        err = np.abs(got / want - 1.0)
        k = np.unravel_index(np.argmax(err), err.shape)
        return Check(case=case, exact=name, quantity=f"ω_i [{quantity}], worst",
                     unit="rad/s", expected=float(want[k]), computed=float(got[k]),
                     error=float(err[k]), tolerance=tol)

    bessel = "Bessel frequency equation, theory.md (3.4) (§8.1)"
    rail = "pinned Bessel equation J0(z0)Y0(z1) = Y0(z0)J0(z1) (§8.1)"
    rows = [
        row("frequencies.exact", bessel,
            exact, natural_frequencies(h, lengths, n, method="exact"), ROUND_OFF),
        row("frequencies.numerical", bessel,
            exact, natural_frequencies(h, lengths, n, method="numerical"), ROUND_OFF),
        row("frequencies.rail.exact", rail,
            pinned, natural_frequencies(h.as_rail(), lengths, n, method="exact"), ROUND_OFF),
        row("frequencies.rail.numerical", rail,
            pinned, natural_frequencies(h.as_rail(), lengths, n, method="numerical"),
            ROUND_OFF),
    ]
    # the direct solver's matrices at a frozen length: 16 elements of order 6 (graded mesh)
    # carry the six lowest modes to ~3e-10; 1e-8 is 30 times that
    direct = []
    for l in lengths:
        t, z = np.array([0.0, 1.0]), np.zeros(2)
        model = DirectModel(h, Kinematics(t, np.full(2, l), z, z, z, z, z, z), elements=16,
                            order=6)
        M, _, K, _ = model.system(0)
        ev = scipy.linalg.eigvals(K.todense(), M.todense()).real
        direct.append(np.sqrt(np.sort(ev))[:n])
    rows.append(row("frequencies.direct", bessel, exact, np.array(direct), 1e-8,
                    where + ", 16 elements of order 6"))
    return rows


# ----------------------------------------------------------------------------
# 2. static sway under a smoothly ramped load
# ----------------------------------------------------------------------------
class SmoothRamp(Ramp):
    """A verification load (Python only, not a case-file kind): :class:`~hoistsim.model.
    loads.Ramp` (constant ``F`` [N] on the conveyance and ``f`` [N/m] on the rope, its checks
    and breakpoint) switched on over ``ramp`` [s] by the smoother
    ``S(s) = s − (2/(3π)) sin 2πs + (1/(12π)) sin 4πs`` (its rate ∝ sin⁴ πs), which leaves
    a frozen mode of frequency ω a free oscillation of at most
    ``8 (2π)⁴/(ω ramp)⁵`` of its static share (docs/verification.md §8.2)."""

    kind = "smooth ramp"

    def shape(self, t) -> np.ndarray:
        s = np.clip(np.asarray(t, dtype=float) / self.ramp, 0.0, 1.0)
        return (s - 2.0 / (3.0 * np.pi) * np.sin(2.0 * np.pi * s)
                + np.sin(4.0 * np.pi * s) / (12.0 * np.pi))


def ramp_residual(omega_ramp: float) -> float:
    """The largest free oscillation [-] :class:`SmoothRamp` leaves of a mode's static share,
    ``8 (2π)⁴/(ω T)⁵`` (to leading order in 1/(ω T))."""
    return 8.0 * (2.0 * np.pi) ** 4 / omega_ramp**5


def static_checks(quick: bool = False) -> list[Check]:
    """The paper's hoist frozen at l = 200 m under F = 100 N (axis x) and f = 1 N/m (axis y):
    the direct solver at rtol = 1e-8 against loads.md (5.3)–(5.5), at the conveyance and at
    mid-rope; and the modal solver's observed order in modes against 3."""
    from ..analysis.case import Case, OutputSettings
    from ..model.profiles import stationary
    from ..solvers.settings import SolverSettings
    from .simulation import simulate

    h, p, l, F, f = _hoist(), _raw(), 200.0, 100.0, 1.0
    w1 = float(bessel_roots(p, l, 1)[0])
    rows = []
    # direct: ω1 T = 300 leaves 5e-9 of ramp residual; the run is asked for rtol = 1e-8;
    # the tolerance is rtol plus twice the ramp residual (modes of either sign)
    rtol, ramp = 1e-8, 300.0 / w1
    loads = (SmoothRamp(force_value=F, ramp=ramp, axis="y"),
             SmoothRamp(rope_value=f, ramp=ramp, axis="x"))
    case = Case(hoist=h, motion=stationary(l, ramp), loads=loads,
                output=OutputSettings(above_mass=(), depths=(l / 2,)),
                solver=SolverSettings(dt=ramp / 400, modes=6))
    r = simulate(case, method="direct", rtol=rtol, progress=False)
    tol = rtol + 2.0 * ramp_residual(300.0)
    what = {"force": "F = 100 N on the conveyance, loads.md (5.3)",
            "rope": "f = 1 N/m on the rope, loads.md (5.4)-(5.5)"}
    for name, where, want, got in (
            ("force", "Y at l = 200 m", static_sway(p, l, F, 0.0), r.mass_displacement_y[-1]),
            ("rope", "Y at l = 200 m", static_sway(p, l, 0.0, f), r.mass_displacement[-1]),
            ("rope.mid_rope", "y at x = l/2", float(static_sway(p, l, 0.0, f, x=l / 2)),
             r.displacement_at_depth[-1, 0])):
        rows.append(Check(case=f"static.{name}.direct",
                          exact=f"static sway under {what[name.split('.')[0]]}",
                          quantity=f"{where}, end of the ramp", unit="m",
                          expected=float(want), computed=float(got),
                          error=abs(got / want - 1.0), tolerance=tol))
    # modal: the truncation error of a static sway decays as n^-3 (§8.2)
    modes = (8, 16) if quick else (10, 20)
    ramp = 150.0 / w1
    loads = (SmoothRamp(force_value=F, ramp=ramp, axis="y"),
             SmoothRamp(rope_value=f, ramp=ramp, axis="x"))
    errs = {"force": [], "rope": []}
    for n in modes:
        case = Case(hoist=h, motion=stationary(l, ramp), loads=loads,
                    output=OutputSettings(above_mass=()),
                    solver=SolverSettings(dt=ramp / 200, modes=n))
        r = simulate(case, method="modal", rtol=1e-8, progress=False)
        errs["force"].append(abs(r.mass_displacement_y[-1] / static_sway(p, l, F, 0.0) - 1))
        errs["rope"].append(abs(r.mass_displacement[-1] / static_sway(p, l, 0.0, f) - 1))
    for axis, e in errs.items():
        order = -observed_order(modes, e)
        rows.append(Check(
            case=f"static.{axis}.modal", exact="static sway, loads.md (5.3)/(5.5); order 3 (§8.2)",
            quantity=f"observed order in modes ({modes[0]} → {modes[-1]}; error {e[-1]:.1e})",
            unit="-", expected=3.0, computed=order, error=abs(order - 3.0), tolerance=0.25))
    return rows


# ----------------------------------------------------------------------------
# 3. the energy balance identity
# ----------------------------------------------------------------------------
def energy_checks(quick: bool = False) -> list[Check]:
    """The energy balance of a loaded hoist: ``max |E(t) − E(0) − ∫ dE/dt − jumps| / max E``
    (:attr:`~hoistsim.analysis.energy.EnergyHistory.balance_residual`) against 0, on the
    paper's hoist at l = 100 m driven by e = 0.02 sin πt m under a smoothly ramped F = 50 N
    and f = 0.5 N/m, modal at rtol = 1e-9, Δt = 0.01 s; and E(t) of the manufactured field
    of §8.5 (moving, loaded) against its closed form."""
    from ..model.excitation import sine
    from ..model.profiles import stationary
    from ..solvers.settings import SolverSettings
    from .case import Case, OutputSettings
    from .simulation import simulate

    T = 4.0 if quick else 10.0
    load = SmoothRamp(force_value=50.0, rope_value=0.5, ramp=T / 2, axis="x")
    case = Case(hoist=_hoist(), motion=stationary(100.0, T), excitation=sine(0.02, np.pi),
                loads=(load,), output=OutputSettings(above_mass=()),
                solver=SolverSettings(dt=0.01, modes=10))
    rtol = 1e-9
    r = simulate(case, method="modal", rtol=rtol, progress=False)
    res = float(np.max(np.abs(r.energy.balance_residual)))
    rows = [Check(case="energy.balance.modal",
                  exact="E(t) − E(0) = ∫ dE/dt dt, theory.md §9, loads.md (4.1) (§8.3)",
                  quantity=f"max |balance residual| / max E over {T:g} s", unit="-",
                  expected=0.0, computed=res, error=res, tolerance=10.0 * rtol)]
    if not quick:  # the same on a moving hoist: a trapezoid's corners fall between samples
        from ..model.profiles import trapezoidal

        moving = case.derive(motion=trapezoidal(50.0, 100.0, 4.0, 0.75),
                             loads=(SmoothRamp(force_value=50.0, rope_value=0.5, ramp=5.0),))
        r = simulate(moving, method="direct", elements=16, rtol=rtol, progress=False)
        res = float(np.max(np.abs(r.energy.balance_residual)))
        rows.append(Check(case="energy.balance.direct.moving",
                          exact="E(t) − E(0) = ∫ dE/dt dt + corner jumps, theory.md §9 (§8.3)",
                          quantity="max |balance residual| / max E, trapezoid 50 → 100 m",
                          unit="-", expected=0.0, computed=res, error=res,
                          tolerance=100.0 * rtol))
    r, load, st = _mms_run(0.05, method="modal", basis="amm", rtol=1e-10)
    want = load.energy(st)
    err = _rel(want, r.energy.energy)
    rows.append(Check(case="energy.manufactured.modal.amm",
                      exact="E(t) of the manufactured field, closed form (§8.5)",
                      quantity="max |E − E_exact| / max E_exact", unit="J",
                      expected=float(np.max(want)), computed=float(np.max(r.energy.energy)),
                      error=err, tolerance=1e-9))
    return rows


# ----------------------------------------------------------------------------
# 4. the paper's printed values
# ----------------------------------------------------------------------------
def paper_checks(quick: bool = False) -> list[Check]:
    """The paper's printed numbers that the model reproduces (Section 4): the rope point
    30 m above the conveyance paid out at 8.17 s, the 73 s run, the two crossings of the
    excitation frequency π rad/s by mode 6."""
    from scipy import optimize

    from ..model.profiles import trapezoidal
    from .resonance import frequencies_along

    motion = trapezoidal(*PAPER_MOTION)
    t_paid = optimize.brentq(lambda t: float(motion(np.array([t])).length[0]) - 30.0,
                             0.0, float(motion.duration), xtol=1e-12)
    rows = [
        Check(case="paper.paid_out", exact="printed: 8.17 s (Section 4, Fig. 5b)",
              quantity="t when the rope point 30 m above the conveyance leaves the sheave",
              unit="s", expected=8.17, computed=t_paid, error=abs(t_paid / 8.17 - 1),
              tolerance=0.005 / 8.17),
        # 2 v/a + (l_end − l_start − v²/a)/v = 16 + 57 s: exact in floating point too
        Check(case="paper.duration", exact="printed: 73 s (Section 4), 2v/a + (Δl − v²/a)/v",
              quantity="duration of the downward motion", unit="s", expected=73.0,
              computed=float(motion.duration), error=abs(motion.duration / 73.0 - 1),
              tolerance=ROUND_OFF),
    ]
    dt = 0.1 if quick else 0.02
    t = np.arange(0.0, float(motion.duration) + dt / 2, dt)
    hist = frequencies_along(_hoist(), motion, t, 6, method="exact",
                             excitation_frequencies=(np.pi,))
    six = [c for c in hist.crossings if c.mode == 6]
    rows.append(Check(
        case="paper.mode6_crossings",
        exact="printed: two resonance zones in the sixth order (Section 4, Figs. 3, 6)",
        quantity="crossings of π rad/s by ω_6 (exact method) during the descent"
                 + "".join(f"; t = {c.time:.2f} s" for c in six),
        unit="-", expected=2.0, computed=float(len(six)), error=float(abs(len(six) - 2)),
        tolerance=0.0))
    return rows


# ----------------------------------------------------------------------------
# 5. a manufactured solution of the full model
# ----------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class ManufacturedLoad(Load):
    """The rope load f(t) [N/m] and the conveyance force F(t) [N] that make
    ``y(x, t) = e(t) + B(t) x`` with ``e = E sin Ωt``, ``B = −E Ω t / l0`` an exact solution of
    the full model (docs/verification.md §8.5), for a two-rope "paper"-law hoist; a Python
    object passed in the case, not a case-file kind.

    Parameters
    ----------
    raw : _Raw
        The hoist's parameters, as the docs write them.
    amplitude, frequency : float
        E [m] and Ω [rad/s] of the head-sheave excitation ``E sin Ωt``.
    l0 : float
        l(0) [m].
    """

    raw: _Raw
    amplitude: float
    frequency: float
    l0: float
    axis: str = "x"
    kind = "manufactured"

    def terms(self, t):
        """``e, ë, B, Ḃ`` at times t [s]."""
        t = np.asarray(t, dtype=float)
        E, W = self.amplitude, self.frequency
        B1 = -E * W / self.l0
        return E * np.sin(W * t), -E * W**2 * np.sin(W * t), B1 * t, B1

    def rope_load(self, st) -> np.ndarray:
        p = self.raw
        _, edd, B, B1 = self.terms(st.time)
        return p.rho1 * (edd + 2.0 * st.velocity * B1 + p.g * B)

    def force(self, st) -> np.ndarray:
        p = self.raw
        e, edd, B, B1 = self.terms(st.time)
        l, v, a = st.length, st.velocity, st.acceleration
        return ((p.m1 + p.me) * (edd + 2.0 * v * B1 + a * B) + p.m1 * (p.g - a) * B
                + p.kg(l) * (e + B * l))

    def sway(self, st) -> np.ndarray:
        """The exact Y(t) = e + B l [m]."""
        e, _, B, _ = self.terms(st.time)
        return e + B * st.length

    def energy(self, st) -> np.ndarray:
        """The exact E(t) of theory.md §9 [J] for this field."""
        p = self.raw
        e, _, B, B1 = self.terms(st.time)
        E_, W = self.amplitude, self.frequency
        ed = E_ * W * np.cos(W * np.asarray(st.time, dtype=float))
        l, v, a = st.length, st.velocity, st.acceleration
        alpha = ed + v * B  # Dy/Dt = α + Ḃ x
        kin = 0.5 * p.rho1 * (alpha**2 * l + alpha * B1 * l**2 + B1**2 * l**3 / 3.0)
        strain = 0.5 * (p.g - a) * (p.m1 * l + 0.5 * p.rho1 * l**2) * B**2
        Yd = alpha + B1 * l
        return kin + strain + 0.5 * (p.m1 + p.me) * Yd**2 + 0.5 * p.kg(l) * (e + B * l) ** 2


#: the manufactured run: the paper's hoist on an S-curve 50 → 100 m (v 4 m/s, a 0.75 m/s²,
#: jerk 0.5 m/s³, 19.3 s) with e = 0.02 sin 2t m
MMS_MOTION = (50.0, 100.0, 4.0, 0.75, 0.5)
MMS_EXCITATION = (0.02, 2.0)


def _mms_run(dt: float, **settings):
    from ..model.excitation import sine
    from ..model.profiles import s_curve
    from ..solvers.settings import SolverSettings
    from .case import Case, OutputSettings
    from .simulation import simulate

    motion = s_curve(*MMS_MOTION)
    load = ManufacturedLoad(raw=_raw(), amplitude=MMS_EXCITATION[0],
                            frequency=MMS_EXCITATION[1], l0=MMS_MOTION[0])
    modes = settings.pop("modes", 8)
    case = Case(hoist=_hoist(), motion=motion, excitation=sine(*MMS_EXCITATION), loads=(load,),
                output=OutputSettings(above_mass=()),
                solver=SolverSettings(dt=dt, modes=modes))
    r = simulate(case, progress=False, **settings)
    st = motion(r.time)
    return r, load, st


def manufactured_checks(quick: bool = False) -> list[Check]:
    """The manufactured solution of §8.5: observed orders in Δt (Newmark, direct and modal
    with the assumed-mode basis, which hold the field exactly) and in modes (modal, true
    modes), and the energy of the field."""
    rows = []
    steps = (0.04, 0.02) if quick else (0.04, 0.02, 0.01)
    exact = "manufactured y = e(t) + B(t) x, §8.5; Newmark order 2"
    for name, settings in (("direct", dict(method="direct", elements=4)),
                           ("modal.amm", dict(method="modal", basis="amm"))):
        errs = []
        for dt in steps:
            r, load, st = _mms_run(dt, integrator="newmark", **settings)
            errs.append(_rel(load.sway(st), r.mass_displacement))
        order = observed_order(steps, errs)
        rows.append(Check(
            case=f"manufactured.dt.{name}", exact=exact,
            quantity=f"observed order in Δt of max|Y − Y_exact| (Δt = {steps[0]:g} → "
                     f"{steps[-1]:g} s; error {errs[-1]:.1e})",
            unit="-", expected=2.0, computed=order, error=abs(order - 2.0), tolerance=0.1))
    modes = (5, 10) if quick else (5, 10, 20)
    errs = []
    for n in modes:
        r, load, st = _mms_run(0.05, method="modal", modes=n, rtol=1e-8 if quick else 1e-10)
        errs.append(_rel(load.sway(st), r.mass_displacement))
    order = -observed_order(modes, errs)
    rows.append(Check(
        case="manufactured.modes.modal", exact="manufactured y = e(t) + B(t) x, §8.5; order 3",
        quantity=f"observed order in modes of max|Y − Y_exact| ({modes[0]} → {modes[-1]}; "
                 f"error {errs[-1]:.1e})",
        unit="-", expected=3.0, computed=order, error=abs(order - 3.0), tolerance=0.25))
    return rows


# ----------------------------------------------------------------------------
# the table
# ----------------------------------------------------------------------------
#: the functions whose rows make the table, each ``(quick: bool) -> list[Check]``
SOURCES: list[Callable[[bool], list[Check]]] = [
    frequency_checks, static_checks, energy_checks, paper_checks, manufactured_checks,
    moving_string_checks, time_reversal_checks,
]

_COLUMNS = ("case", "exact", "quantity", "unit", "expected", "computed", "error", "tolerance")


def verify(quick: bool = False, progress: Callable[[str], None] | None = None):
    """Run every row of :data:`SOURCES` and return the table.

    Parameters
    ----------
    quick : bool
        A subset on coarser sizes (every family of rows represented), within 10 s.
    progress : callable, optional
        Called with each source's name before it runs.

    Returns
    -------
    xarray.Dataset
        Dimension ``check``; variables ``case``, ``exact``, ``quantity``, ``unit`` (text),
        ``expected``, ``computed`` [unit], ``error``, ``tolerance`` [-], ``passed`` (bool);
        attributes ``hoistsim_version``, ``quick``, ``all_passed`` (0 or 1), ``wall_time``
        [s].
    """
    import xarray as xr

    from .._version import __version__

    start = time.perf_counter()
    rows: list[Check] = []
    for source in SOURCES:
        if progress is not None:
            progress(source.__name__)
        rows += source(quick)
    data = {c: ("check", np.array([getattr(r, c) for r in rows],
                                  dtype=float if c in ("expected", "computed", "error",
                                                       "tolerance") else str))
            for c in _COLUMNS}
    data["passed"] = ("check", np.array([r.passed for r in rows], dtype=bool))
    ok = all(r.passed for r in rows)
    return xr.Dataset(data, attrs={
        "hoistsim_version": __version__, "quick": int(bool(quick)), "all_passed": int(ok),
        "wall_time": time.perf_counter() - start,
        "title": "hoistsim verify: hoistsim against exact answers (docs/verification.md §8)",
    })
