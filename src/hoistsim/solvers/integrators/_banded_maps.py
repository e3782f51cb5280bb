"""The factored step maps and estimate filters of banded (direct-solver) steps.

The dense path of :mod:`._collocation_maps` forms each step's affine map ``G (5n, 2n + 1)``
and the estimate's filter ``P (n, 2n)`` as matrices.  For a banded system that costs
``2n + 1`` (and ``2n``) banded right-hand sides per step; kept LU-factored, each is applied
to the one vector it meets, for one banded solve.  Both behave like the dense arrays where
the stepper needs them to: indexing the first axis (the steps), :meth:`empty` and item
assignment.
"""

from __future__ import annotations

import numpy as np

from .banded import BandedStack, band_matvec
from .tableaux import Tableau

__all__ = ["BandedStepMaps", "BandedFilter"]


def _factor(lu: np.ndarray, piv: np.ndarray, k: int, P: int) -> None:
    """LU-factor the banded matrix ``lu[k]`` in place, stored transposed (``(columns, 2P + 1
    + P rows)``, C-contiguous: LAPACK's Fortran-ordered storage with ``P`` extra rows, so
    that LAPACK works on it without a copy); NaN if singular (the non-finite check of the
    recurrence then reports it)."""
    from scipy.linalg.lapack import dgbtrf  # banded systems only: keeps modal runs off scipy

    out, piv[k], info = dgbtrf(lu[k].T, P, P, overwrite_ab=1)
    if not np.shares_memory(out, lu[k]):
        lu[k] = out.T
    if info != 0:
        lu[k] = np.nan


class _PerStep:
    """Arrays with the steps on their first axis, indexed and assigned like one array."""

    arrays: dict

    def _like(self, arrays: dict):
        raise NotImplementedError

    def __len__(self) -> int:
        return self.arrays["h"].size

    @property
    def finite(self) -> bool:
        return all(bool(np.all(np.isfinite(v))) for v in self.arrays.values())

    def __getitem__(self, index):
        return self._like({k: v[index] for k, v in self.arrays.items()})

    def empty(self, size: int):
        """``size`` steps to be assigned."""
        return self._like({k: np.empty((size,) + v.shape[1:], v.dtype)
                           for k, v in self.arrays.items()})

    def __setitem__(self, index, other) -> None:
        for k, v in self.arrays.items():
            v[index] = other.arrays[k]


class BandedStepMaps(_PerStep):
    """The affine step maps of a block of banded steps, kept factored: ``G[k] @ z`` is
    formed for the one state ``z`` it is applied to, never as a ``(5n, 2n + 1)`` matrix.

    Block ``(i, j)`` of the stage matrix, ``δ_ij M_i + h A_ij C_i + h² (A²)_ij K_i``, has
    entry ``(a, b)`` at row ``a s + i`` and column ``b s + j`` of the interleaved matrix
    (half-bandwidth ``P = (p + 1) s − 1``), which is LU-factored once per step; applying a
    map is one banded right-hand side, ``O(n P)``, instead of ``2n + 1`` of them.  Indexing
    the first axis, :meth:`empty` and item assignment work as on the dense ``G``.

    Attributes
    ----------
    arrays : dict of ndarray
        Per step (first axis ``B``): ``lu (B, s n, 3P + 1)`` (LAPACK's band storage,
        transposed), ``piv (B, s n)``, the stage
        matrices ``K, C (B, s, 2p + 1, n)`` (banded), the loads ``F (B, s, n)`` and ``h (B,)``.
    """

    def __init__(self, tab: Tableau, p: int, arrays: dict) -> None:
        self.tab, self.p, self.arrays = tab, p, arrays
        s, n = tab.stages, arrays["F"].shape[-1]
        self.n, self.P = n, (p + 1) * s - 1
        self._bA, self._dA = tab.b @ tab.A, tab.d @ tab.A

    @classmethod
    def build(cls, tab: Tableau, h, Ms: BandedStack, Cs: BandedStack, Ks: BandedStack,
              Fs) -> BandedStepMaps:
        """Factor the stage matrices of steps of lengths ``h (B,)`` [s] (``ab (B, s, 2p+1, n)``)."""
        B, s, n, p = Ms.ab.shape[0], tab.stages, Ms.ab.shape[-1], Ms.p
        A, A2 = tab.A, tab.A @ tab.A
        h1, h2 = h[:, None, None], (h * h)[:, None, None]
        P, w = (p + 1) * s - 1, (2 * p + 1) * s
        # entry (r, b) of block (i, j) is at row 2P + (r − p)s + i − j and column b s + j of
        # LAPACK's storage (P more rows for the factors), kept transposed: for the columns
        # of stage j, rows (r, i) are one contiguous run starting at 2P − p s − j
        # (every other row is set to zero once, not the whole array first)
        Mt = Ms.ab.transpose(0, 3, 2, 1)  # (B, b, r, i)
        hC = (h1[..., None] * Cs.ab).transpose(0, 3, 2, 1)
        h2K = (h2[..., None] * Ks.ab).transpose(0, 3, 2, 1)
        ab = np.empty((B, s * n, 3 * P + 1))
        for j in range(s):
            blk = hC * A[:, j]
            blk += h2K * A2[:, j]
            blk[..., j] += Mt[..., j]
            r0 = 2 * P - p * s - j
            ab[:, j::s, r0:r0 + w] = blk.reshape(B, n, w)
            ab[:, j::s, :r0] = 0.0
            ab[:, j::s, r0 + w:] = 0.0
        piv = np.empty((B, s * n), dtype=np.int32)
        for k in range(B):
            _factor(ab, piv, k, P)
        ch = tab.c[None, :, None, None] * h[:, None, None, None]
        return cls(tab, p, {"lu": ab, "piv": piv, "K": Ks.ab, "C": Cs.ab + ch * Ks.ab,
                            "F": Fs, "h": h})

    def _like(self, arrays: dict) -> BandedStepMaps:
        return BandedStepMaps(self.tab, self.p, arrays)

    def _matvec(self, ab: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``A_i x`` for the banded stage matrices ``ab (s, 2p + 1, n)``: ``(s, n)``, by
        BLAS's ``dgbmv`` on each (the storage is BLAS's band storage with ``kl = ku = p``;
        a third of :func:`~.banded.band_matvec`'s time for one vector, per call; BLAS wants
        at least ``2p + 1`` rows, so a smaller system, one or two elements, takes the
        latter)."""
        n, p = self.n, self.p
        if n < 2 * p + 1:
            return band_matvec(ab, x, p)
        from scipy.linalg.blas import dgbmv

        return np.stack([dgbmv(n, n, p, p, 1.0, a, x) for a in ab])

    def apply(self, k: int, z: np.ndarray) -> np.ndarray:
        """``G[k] @ z`` for ``z = [q0; v0; 1]``: rows ``q1, v1, a1, e_q, e_v`` ``(5n,)``."""
        a, n, s = self.arrays, self.n, self.tab.stages
        q0, v0 = z[:n], z[n:2 * n]
        rhs = a["F"][k] - self._matvec(a["K"][k], q0) - self._matvec(a["C"][k], v0)
        from scipy.linalg.lapack import dgbtrs

        x, _ = dgbtrs(a["lu"][k].T, self.P, self.P, rhs.T.reshape(-1), a["piv"][k])
        X = x.reshape(n, s).T  # (s, n)
        h = float(a["h"][k])
        return np.concatenate([q0 + h * v0 + h * h * (self._bA @ X), v0 + h * (self.tab.b @ X),
                               X[-1], h * h * (self._dA @ X), h * (self.tab.d @ X)])


class BandedFilter(_PerStep):
    """The estimate's filter ``(I − γhJ)⁻¹`` of banded steps, kept factored (RADAU5's, as in
    :func:`._collocation_maps._filter_maps`): ``x_v = (M + γhC + γ²h²K)⁻¹ (M e_v − γh K e_q)``
    with the step-end matrices, one banded solve per step instead of a dense ``(n, 2n)``.

    Attributes
    ----------
    arrays : dict of ndarray
        Per step: ``lu (B, n, 3p + 1)`` (transposed), ``piv (B, n)``,
        ``M, K (B, 2p + 1, n)`` (banded) and ``h`` = ``γh (B,)`` [s].
    """

    def __init__(self, p: int, arrays: dict) -> None:
        self.p, self.arrays = p, arrays

    def _like(self, arrays: dict) -> BandedFilter:
        return BandedFilter(self.p, arrays)

    @classmethod
    def build(cls, gh: np.ndarray, Me: BandedStack, Ce: BandedStack,
              Ke: BandedStack) -> BandedFilter:
        """Factor ``Me + γh Ce + (γh)² Ke`` for ``gh = γh (B,)`` [s]."""
        p, B, n = Me.p, Me.ab.shape[0], Me.ab.shape[-1]
        g = gh[:, None, None]
        lu = np.zeros((B, n, 3 * p + 1))  # LAPACK's storage (p rows on top), transposed
        lu[:, :, p:] = (Me.ab + g * Ce.ab + g**2 * Ke.ab).transpose(0, 2, 1)
        piv = np.empty((B, n), dtype=np.int32)
        for k in range(B):
            _factor(lu, piv, k, p)
        return cls(p, {"lu": lu, "piv": piv, "M": Me.ab, "K": Ke.ab, "h": gh})

    def apply(self, x: np.ndarray) -> np.ndarray:
        """The filtered velocity estimates ``(B, n)`` from ``x = [e_v; e_q] (B, 2n)``."""
        from scipy.linalg.lapack import dgbtrs

        a, p = self.arrays, self.p
        n = a["M"].shape[-1]
        rhs = (band_matvec(a["M"], x[:, :n], p)
               - a["h"][:, None] * band_matvec(a["K"], x[:, n:], p))
        out = np.empty_like(rhs)
        for k in range(rhs.shape[0]):
            out[k], _ = dgbtrs(a["lu"][k].T, p, p, rhs[k], a["piv"][k])
        return out
