"""The weak form's matrices of the true modes, tabulated in the rope length
(docs/theory.md §6.6).

The true modes depend on ``l`` alone (§6.3), and the motion enters the weak form (6.4) only
through factors of functions of ``l``.  With ``κ' = dκ/dl``, ``Q₁ = κ'x + κ`` and
``P₂ = κ''x + 2κ'``, the material derivatives of ``U = sin(κx)`` are
``DU/Dt = v cos(κx) Q₁`` and ``D²U/Dt² = v² [cos(κx) P₂ − sin(κx) Q₁²] + a cos(κx) Q₁``, and
at the conveyance ``φ̇ = v φ'``, ``φ̈ = v² φ'' + a φ'``.  So

    M = M(l)                                                      (6.4a)
    C = v C₁(l)                                                   (6.4b)
    K = W(l) s sᵀ + (g − a) K_T(l) + v² K_v(l) + (a/2) C₁(l)      (6.4c)
    F = −χ F_χ(l) + (e/l)(g − a) F_T(l) + f F_f(l) + F φ(l)       (6.4d; docs/loads.md (2.2))

``C₁`` and ``K_v`` are ``C`` and the inertia part of ``K`` at ``v = 1, a = 0``; ``K_T`` and
``F_T`` carry the tension ``[m1 + ρ1 (l − x)]`` per unit ``g − a`` (``Hoist.tension_profile``:
a uniform ``T1`` per unit 1); ``F_χ = ρ1 ∫ (1 − ξ) U_j``,
``F_f = ∫ U_j``.  Every part but the guide springs' weight ``W`` (which grows without
bound at the anchors, and is evaluated at each time) is smooth in ``l`` and is interpolated
by Chebyshev polynomials on panels of ``l``, refined until the last coefficients are below
:data:`TOLERANCES` of each part's size.  A stage time then costs one polynomial evaluation
instead of the sines at every quadrature point.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np
from numpy.polynomial.chebyshev import chebvander

from ...model.kinematics import Kinematics
from .basis import _sine_values
from .matrices import (
    boundary_load,
    damping_matrix,
    inertia_load,
    inertia_stiffness,
    lift_acceleration,
    mass_matrix,
    rope_load,
    tension_stiffness,
)
from .values import BasisValues

__all__ = ["MatrixTable", "PanelTable", "most_bytes"]

#: the degree of the Chebyshev interpolant on each panel
DEGREE = 24
#: the largest of a panel's last two Chebyshev coefficients, relative to its part's size:
#: per part of :attr:`MatrixTable.PARTS`, as the phase table's (Θ, Θ', Θ'') enter them
TOLERANCES = {"M": 1e-11, "C1": 1e-10, "Kv": 1e-9, "KT": 1e-11, "s": 1e-11, "Fchi": 1e-11,
              "FT": 1e-11, "Ff": 1e-11, "phi": 1e-11}
#: the most panels, memory [bytes] and evaluations of the parts a table may take (beyond:
#: no table, and the matrices are assembled at each time)
MAX_PANELS, MAX_BYTES, MAX_EVALUATIONS = 512, 64 * 2**20, 6000
#: the shortest span of lengths [m] tabulated: on less the phases' derivatives are at their
#: rounding floor (theory §6.6), and a run that short has few stage times to save
MIN_SPAN = 1.0
#: the first panels when there are no phase-table nodes to place them by (then equal in
#: length, and the fewest placed by the nodes); the lengths evaluated at once while building
FIRST_PANELS, CHUNK = 8, 64


#: the tables (or refusals) kept for the next run of the same basis and span
CACHED = 2
_CACHE: OrderedDict = OrderedDict()
_LOCK = threading.Lock()


def _points(d: int) -> np.ndarray:
    """Chebyshev points of the second kind on [−1, 1], ``cos(πj/d)``."""
    return np.cos(np.pi * np.arange(d + 1) / d)


def _to_coefficients(d: int) -> np.ndarray:
    """The matrix taking values at :func:`_points` to Chebyshev coefficients (DCT-I)."""
    j = np.arange(d + 1)
    T = np.cos(np.pi * np.outer(j, j) / d) * (2.0 / d)
    T[:, [0, d]] *= 0.5
    T[[0, d], :] *= 0.5
    return T


def _chunked(f, x: np.ndarray) -> np.ndarray:
    """``f(x)`` on :data:`CHUNK` points at a time (the basis arrays of a chunk are what an
    evaluation holds), ``(m, N)``."""
    return np.concatenate([f(x[k:k + CHUNK]) for k in range(0, x.size, CHUNK)])


def _layout(n: int) -> dict[str, tuple[slice, tuple[int, ...]]]:
    """Where each part of :attr:`MatrixTable.PARTS` sits in a table's values of ``n`` modes,
    and its shape: ``{name: (slice, shape)}``."""
    out, start = {}, 0
    for name in MatrixTable.PARTS:
        shape = (n, n) if name in MatrixTable.MATRICES else (n,)
        size = int(np.prod(shape))
        out[name], start = (slice(start, start + size), shape), start + size
    return out


def most_bytes(n: int, quadrature: int) -> float:
    """The most memory [bytes] a table of ``n`` modes on ``quadrature`` Gauss points takes
    while it is built (its values and coefficients, at most :data:`MAX_EVALUATIONS` of them
    and :data:`MAX_BYTES`) and the basis arrays of one chunk of lengths."""
    values = 8.0 * MAX_EVALUATIONS * (4 * n * n + 5 * n)  # the sizes of _layout(n)
    return min(float(MAX_BYTES), 2.0 * values) + 8.0 * 12 * CHUNK * quadrature * n


class PanelTable:
    """Functions of one variable, ``(N,)`` values each, as Chebyshev interpolants on panels.

    Attributes
    ----------
    edges : (P + 1,) ndarray
        The panels' ends, ascending.
    coefficients : (P, d + 1, N) ndarray
        Each panel's Chebyshev coefficients (NaN on a panel that did not converge).
    valid : (P,) ndarray of bool
        Panels whose interpolant met the tolerance (elsewhere the caller evaluates exactly).
    """

    def __init__(self, edges: np.ndarray, coefficients: np.ndarray, valid: np.ndarray) -> None:
        self.edges, self.coefficients, self.valid = edges, coefficients, valid
        self.degree = coefficients.shape[1] - 1

    @classmethod
    def build(cls, f, lo: float, hi: float, groups, tolerance, floors=None,
              degree: int = DEGREE, max_panels: int = MAX_PANELS, max_bytes: int = MAX_BYTES,
              max_evaluations: int = MAX_EVALUATIONS, first=None) -> PanelTable | None:
        """Interpolate ``f(x (m,)) -> (m, N)`` on ``[lo, hi]``.

        ``groups`` are slices of the ``N`` values that share a size (a matrix, a vector),
        ``tolerance`` one number per group: a panel is final when its last two coefficients
        are within ``tolerance`` of their group's largest value (at least ``floors``, one
        number per group, default 0: the size of a quantity whose values may all be
        round-off); otherwise it is halved.  A panel shorter than 10⁻⁶ of the span is kept
        as not valid.  None when ``f`` is not finite, or the table would pass
        ``max_panels``, ``max_bytes`` (its values and coefficients while it is built) or
        ``max_evaluations`` of ``f`` — each checked before the evaluations that would.
        """
        if not hi > lo:
            return None
        d, x, to_c = degree, _points(degree), _to_coefficients(degree)
        per_panel = 8.0 * (d + 1) * groups[-1].stop  # the bytes of one panel's values
        floors = [0.0] * len(groups) if floors is None else floors
        pending = np.linspace(lo, hi, FIRST_PANELS + 1) if first is None else first
        pending = np.stack([pending[:-1], pending[1:]], axis=1)
        done, scale, min_width, evaluated = [], None, 1e-6 * (hi - lo), 0
        while pending.size:
            m = pending.shape[0]
            evaluated += m * (d + 1)
            if (len(done) + m > max_panels or evaluated > max_evaluations
                    or (len(done) + 2 * m) * per_panel > max_bytes):
                return None
            a, b = pending[:, :1], pending[:, 1:]
            vals = _chunked(f, (0.5 * (a + b) + 0.5 * (b - a) * x[None, :]).ravel())
            vals = vals.reshape(m, d + 1, -1)
            if not np.all(np.isfinite(vals)):
                return None
            if scale is None:
                size = np.abs(vals).max(axis=(0, 1))
                scale = np.empty_like(size)
                for g, tol, floor in zip(groups, tolerance, floors, strict=True):
                    scale[g] = tol * max(size[g].max(), floor)
            coef = np.einsum("kj,pjn->pkn", to_c, vals)
            tail = np.abs(coef[:, -2:]).max(axis=1)
            ok = np.all(tail <= scale, axis=1)
            short = (b - a)[:, 0] < min_width
            for k in np.flatnonzero(ok | short):
                done.append((pending[k, 0], pending[k, 1], coef[k], bool(ok[k])))
            split = pending[~(ok | short)]
            mid = 0.5 * split.sum(axis=1, keepdims=True)
            pending = np.concatenate([np.concatenate([split[:, :1], mid], 1),
                                      np.concatenate([mid, split[:, 1:]], 1)])
        done.sort(key=lambda item: item[0])
        edges = np.array([item[0] for item in done] + [done[-1][1]])
        coefficients = np.stack([item[2] for item in done])
        valid = np.array([item[3] for item in done])
        coefficients[~valid] = np.nan
        return cls(edges, coefficients, valid)

    def valid_at(self, x: np.ndarray) -> np.ndarray:
        """``(m,)`` bool: which ``x`` lie in the span on a valid panel."""
        inside = (self.edges[0] <= x) & (x <= self.edges[-1])
        return inside & self.valid[self._panels(x)]

    def _panels(self, x: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.edges, x, side="right") - 1, 0, self.valid.size - 1)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """The interpolated values at ``x (m,)``: ``(m, N)``."""
        idx = self._panels(x)
        out = np.empty((x.size, self.coefficients.shape[2]))
        for p in np.unique(idx):
            sel = idx == p
            a, b = self.edges[p], self.edges[p + 1]
            out[sel] = chebvander((2.0 * x[sel] - (a + b)) / (b - a), self.degree) \
                @ self.coefficients[p]
        return out


class MatrixTable:
    """``M, C, K, F`` of a :class:`~.basis.TrueModeBasis` at any times of a run, from its
    parts tabulated on the run's lengths (module docstring).

    Build with :meth:`build`; None when the parts cannot be tabulated (then the matrices
    are assembled at each time, as without a table).
    """

    #: the parts of the module docstring, in the order of the table's values
    PARTS = ("M", "C1", "Kv", "KT", "s", "Fchi", "FT", "Ff", "phi")
    MATRICES = ("M", "C1", "Kv", "KT")

    def __init__(self, basis, table: PanelTable) -> None:
        self.basis, self.table, self.n = basis, table, basis.n

    @classmethod
    def build(cls, basis, phases, xi: np.ndarray, weights: np.ndarray, lo: float,
              hi: float) -> MatrixTable | None:
        """Tabulate the parts of ``basis`` (its phases from the length table ``phases``, the
        Gauss rule ``xi, weights`` on [0, 1]) on ``[lo, hi]`` [m].

        The last :data:`CACHED` tables (or refusals) are kept, by basis and span: the two
        axes of a loaded run, its run on fewer modes, and the two directions of a clearance
        check build each table once."""
        if hi - lo < MIN_SPAN:
            return None
        key = (basis.hoist, basis.modal_hoist, basis.n, xi.size, float(lo), float(hi))
        with _LOCK:
            if key in _CACHE:
                _CACHE.move_to_end(key)
                return _CACHE[key]
        made = cls._build(basis, phases, xi, weights, lo, hi)
        with _LOCK:
            _CACHE[key] = made
            while len(_CACHE) > CACHED:
                _CACHE.popitem(last=False)
        return made

    @classmethod
    def _build(cls, basis, phases, xi, weights, lo: float, hi: float) -> MatrixTable | None:
        layout = _layout(basis.n)
        groups = [layout[p][0] for p in cls.PARTS]
        # U = sin(κx) is of size 1 whatever its values at the conveyance: φ of a conveyance
        # held by rigid rails is round-off, and is judged against 1
        floors = [1.0 if p == "phi" else 0.0 for p in cls.PARTS]
        table = PanelTable.build(lambda l: _parts(basis, phases, xi, weights, l), lo, hi,
                                 groups, [TOLERANCES[p] for p in cls.PARTS], floors,
                                 first=_first_edges(phases, lo, hi, groups[-1].stop))
        return None if table is None else cls(basis, table)

    def valid_at(self, l: np.ndarray) -> np.ndarray:
        """``(k,)`` bool: which lengths ``l`` [m] the table answers (the others are
        assembled)."""
        return self.table.valid_at(l)

    def system(self, kin: Kinematics):
        """``M, C, K (k, n, n)`` and ``F (k, n)`` at the times of ``kin`` (lengths on valid
        panels)."""
        h, vals = self.basis.hoist, self.table(kin.l)
        p = {name: vals[:, sl].reshape((-1,) + shape)
             for name, (sl, shape) in _layout(self.n).items()}
        v, a = kin.v[:, None], kin.a[:, None]
        ga = h.tension_factor(a)  # g − a, or 1 for a uniform tension
        W, s = self.basis.spring_weight(kin.l), p["s"]
        C = v[:, :, None] * p["C1"]
        K = (W[:, :, None] * s[:, :, None] * s[:, None, :] + ga[:, :, None] * p["KT"]
             + (v * v)[:, :, None] * p["Kv"] + (0.5 * a)[:, :, None] * p["C1"])
        F = (-lift_acceleration(kin)[:, None] * p["Fchi"]
             + (kin.e / kin.l * h.tension_factor(kin.a))[:, None] * p["FT"]
             + kin.f[:, None] * p["Ff"] + kin.F[:, None] * p["phi"])
        return p["M"], C, K, F


def _first_edges(phases, lo: float, hi: float, size: int) -> np.ndarray | None:
    """The first panels' ends [m]: every k-th node of the phase table, which are dense where
    the phases bend (28 % fewer evaluations of the parts than equal panels on the paper's
    hoist and at m1 = 1 kg): up to 32 panels, fewer when their values would take more than a
    quarter of :data:`MAX_BYTES`."""
    nodes = phases.nodes[(phases.nodes >= lo) & (phases.nodes <= hi)]
    count = int(np.clip(MAX_BYTES // (4 * 8 * (DEGREE + 1) * size), FIRST_PANELS, 32))
    if nodes.size < 2 * count:
        return None
    inner = nodes[::nodes.size // count]
    inner = inner[(inner > lo + 1e-6 * (hi - lo)) & (inner < hi - 1e-6 * (hi - lo))]
    return np.concatenate([[lo], inner, [hi]])


def _parts(basis, phases, xi: np.ndarray, weights: np.ndarray, l: np.ndarray) -> np.ndarray:
    """The parts of the module docstring at lengths ``l (m,)``, flattened ``(m, N)``: the
    basis at ``v = 1, a = 0`` (where ``DU/Dt = cos(κx) Q₁``, ``D²U/Dt² = cos(κx) P₂ −
    sin(κx) Q₁²``, and ``dU(l)/dt = φ'``, ``d²U(l)/dt² = φ''``) through the functions of
    :mod:`.matrices`."""
    h, m = basis.hoist, l.size
    zero = np.zeros(m)
    kin = Kinematics(zero, l, zero + 1.0, zero, zero, zero, zero, zero)
    theta = phases.jet(kin.length_jet())
    U, Ux, DU, DDU = _sine_values(theta / kin.length_jet(), xi, kin)
    phi = theta.sin()
    _, s = basis.spring_factors(l, theta.f, phi.f)
    b = BasisValues(U, Ux, DU, DDU, phi.f, phi.f1, phi.f2, None)
    lc = l[:, None]
    rho_w = h.rho1 * lc * weights[None, :]
    tension_w = h.tension_profile(lc * xi[None, :], lc) * lc * weights[None, :]
    parts = {"M": mass_matrix(b, rho_w, h.end_mass), "C1": damping_matrix(b, rho_w, h.end_mass),
             "Kv": inertia_stiffness(b, rho_w, h.end_mass), "KT": tension_stiffness(b, tension_w),
             "s": s, "Fchi": inertia_load(b, xi, rho_w), "FT": boundary_load(b, tension_w),
             "Ff": rope_load(b, lc * weights[None, :]), "phi": phi.f}
    return np.concatenate([parts[p].reshape(m, -1) for p in MatrixTable.PARTS], axis=1)

