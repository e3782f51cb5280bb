"""Natural frequencies along a motion: ω_i(t) with its time derivatives, and the
resonance crossings ω_i(t) = Ω with the excitation frequencies."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.hoist import Hoist
from ..model.jet import Jet
from ..model.spectrum import constant_wave_velocity, implicit_jet, sine_residual
from .variables import dataset

__all__ = ["Crossing", "FrequencyHistory", "frequencies_along", "resonance_crossings"]


@dataclass(frozen=True)
class Crossing:
    """A resonance crossing: ω_mode(t) equals an excitation frequency.

    Attributes
    ----------
    mode : int; frequency : [rad/s]; time : [s]; length : [m];
    rising : bool (True when ω_mode grows through the excitation frequency)
    """

    mode: int
    frequency: float
    time: float
    length: float
    rising: bool


@dataclass(frozen=True)
class FrequencyHistory:
    """Natural frequencies along a motion, with their time derivatives.

    Attributes
    ----------
    time : (n_t,) [s]; length : (n_t,) [m]; omega, omega_dot, omega_ddot :
    (n_t, n_modes) [rad/s], [rad/s²], [rad/s³]; method : str;
    crossings : tuple of Crossing
    """

    time: np.ndarray
    length: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    omega_ddot: np.ndarray
    method: str
    crossings: tuple[Crossing, ...] = field(default=())

    def to_xarray(self):
        """The history as an ``xarray.Dataset`` (time, mode)."""
        ds = dataset({"length": self.length, "omega": self.omega, "omega_dot": self.omega_dot,
                        "omega_ddot": self.omega_ddot},
                       {"time": self.time, "mode": np.arange(1, self.omega.shape[1] + 1)},
                       {"method": self.method})
        ds["omega"].attrs["long_name"] = f"natural frequency of the frozen system ({self.method})"
        return ds


def frequencies_along(
    hoist: Hoist,
    motion,
    time,
    n_modes: int,
    *,
    method: str = "modified",
    frozen_acceleration: bool = True,
    constant_tension: str = "bottom",
    excitation_frequencies=(),
) -> FrequencyHistory:
    """ω_i(t), dω_i/dt and d²ω_i/dt² of the frozen hoist along a motion.

    Parameters
    ----------
    hoist : Hoist
    motion : callable
        A motion profile (``motion(t) -> MotionState``).
    time : (n_t,) array_like
        Times [s].
    n_modes : int
    method : {"modified", "constant", "exact", "numerical"}
        Derivatives are exact (implicit differentiation of the frequency equation) for
        all but ``numerical``, whose derivatives are those of ``exact``.
    frozen_acceleration : bool
        If True the tension uses a(t) (the paper's choice: ω jumps where a jumps);
        if False a = 0, so that ω depends on l alone and is as smooth as l(t).
    excitation_frequencies : sequence of float
        Ω [rad/s] for which resonance crossings are listed.
    """
    from .frequencies import _exact_residual, natural_frequencies

    st = motion(np.asarray(time, dtype=float))
    hoist.check_length("motion length", st.length)
    acc = st.acceleration if frozen_acceleration else np.zeros_like(st.acceleration)
    hoist.check_acceleration("motion acceleration", acc)
    jerk = st.jerk if frozen_acceleration else np.zeros_like(st.jerk)
    omega = natural_frequencies(
        hoist, st.length, n_modes, method=method, accel=acc, constant_tension=constant_tension
    )
    lj = Jet(st.length[:, None], st.velocity[:, None], st.acceleration[:, None])
    aj = Jet(acc[:, None], jerk[:, None], np.zeros_like(acc)[:, None])
    if method in ("modified", "constant"):

        def speed(l, a):
            if method == "modified":
                return hoist.wave_velocity(l, a)
            return constant_wave_velocity(hoist, l, a, constant_tension)

        c = speed(lj, aj)
        theta0 = omega * st.length[:, None] / c.f
        th = implicit_jet(lambda th, l, a: sine_residual(hoist, th, l, a, speed(l, a)),
                           theta0, lj, aj)
        om = th * c / lj
    else:
        om = implicit_jet(lambda o, l, a: _exact_residual(hoist, o, l, a), omega, lj, aj)
    crossings = resonance_crossings(st.time, st.length, omega, excitation_frequencies)
    return FrequencyHistory(st.time, st.length, omega, om.f1, om.f2, method, crossings)


def resonance_crossings(time, length, omega, excitation_frequencies) -> tuple[Crossing, ...]:
    """Times and lengths where ω_i(t) crosses each excitation frequency (linear interpolation).

    Parameters
    ----------
    time, length : (n_t,) arrays [s], [m]
    omega : (n_t, n_modes) array [rad/s]
    excitation_frequencies : sequence of float [rad/s]
    """
    out: list[Crossing] = []
    time = np.asarray(time, float)
    length = np.asarray(length, float)
    for W in np.atleast_1d(np.asarray(excitation_frequencies, dtype=float)):
        d = omega - W
        for m in range(omega.shape[1]):
            s = np.sign(d[:, m])
            idx = np.flatnonzero(s[:-1] * s[1:] < 0)
            exact = np.flatnonzero(s[1:-1] == 0) + 1
            for k in idx:
                f = d[k, m] / (d[k, m] - d[k + 1, m])
                out.append(
                    Crossing(
                        m + 1,
                        float(W),
                        float(time[k] + f * (time[k + 1] - time[k])),
                        float(length[k] + f * (length[k + 1] - length[k])),
                        bool(d[k + 1, m] > d[k, m]),
                    )
                )
            for k in exact:
                out.append(
                    Crossing(m + 1, float(W), float(time[k]), float(length[k]),
                             bool(d[k + 1, m] > d[k - 1, m]))
                )
    return tuple(sorted(out, key=lambda c: (c.time, c.mode)))
