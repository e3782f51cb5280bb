"""Banded square matrices: one (:class:`Banded`, enough algebra for a Newmark step: +,
scalar ·, @, solve) or a stack of them at many times (:class:`BandedStack`, what a
system returns to the collocation integrator).

Storage is LAPACK's (``scipy.linalg.solve_banded`` with ``l = u = p``):
``ab[p + i − j, j] = A[i, j]``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Banded", "BandedStack", "band_matvec", "solve"]


def band_matvec(ab: np.ndarray, x: np.ndarray, p: int) -> np.ndarray:
    """``A x`` for matrices in this storage, ``ab (..., 2p + 1, n)``, and ``x (..., n)``:
    ``(..., n)``.

    ``y_i = Σ_r ab[r, i − r + p] x_{i − r + p}``: the products padded by ``p`` each side
    and gathered along the diagonals."""
    n = ab.shape[-1]
    Z = np.zeros(ab.shape[:-1] + (n + 2 * p,))
    np.multiply(ab, x[..., None, :], out=Z[..., p:p + n])
    r = np.arange(2 * p + 1)[:, None]
    return Z[..., r, np.arange(n)[None, :] - r + 2 * p].sum(axis=-2)


class Banded:
    """Square matrix of half-bandwidth ``p`` stored as ``ab (2p + 1, n)``."""

    __array_ufunc__ = None  # ``float * Banded`` uses Banded.__rmul__

    def __init__(self, ab: np.ndarray, p: int) -> None:
        self.ab, self.p = ab, p

    @classmethod
    def from_dense(cls, A: np.ndarray, p: int) -> Banded:
        n = A.shape[0]
        ab = np.zeros((2 * p + 1, n))
        for d in range(-p, p + 1):  # d = i − j
            i = np.arange(max(0, d), min(n, n + d))
            ab[p + d, i - d] = A[i, i - d]
        if not np.allclose(cls(ab, p).todense(), A, rtol=0, atol=1e-12 * np.abs(A).max()):
            raise ValueError(f"matrix is not banded with half-bandwidth {p}")
        return cls(ab, p)

    def todense(self) -> np.ndarray:
        return BandedStack(self.ab, self.p).todense()

    def __add__(self, other: Banded) -> Banded:
        return Banded(self.ab + other.ab, self.p)

    def __mul__(self, c: float) -> Banded:
        return Banded(c * self.ab, self.p)

    __rmul__ = __mul__

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        return band_matvec(self.ab, x, self.p)


def solve(A, b: np.ndarray) -> np.ndarray:
    """Solve ``A x = b`` for a :class:`Banded` or dense ``A``."""
    if isinstance(A, Banded):
        from scipy.linalg import solve_banded  # imported where used: modal runs need no scipy

        return solve_banded((A.p, A.p), A.ab, b, check_finite=False)
    return np.linalg.solve(A, b)


class BandedStack:
    """``k`` square matrices of half-bandwidth ``p``, stored as ``ab (k, 2p + 1, n)``.

    What a banded system returns to :func:`~hoistsim.solvers.integrators.collocation.integrate`
    in place of a dense ``(k, n, n)`` array: indexing the first axis gives a stack again,
    :meth:`todense` the dense array.
    """

    __array_ufunc__ = None

    def __init__(self, ab: np.ndarray, p: int) -> None:
        self.ab, self.p = ab, p

    @property
    def shape(self) -> tuple[int, ...]:
        """``(..., n, n)`` of the dense stack."""
        return self.ab.shape[:-2] + (self.ab.shape[-1],) * 2

    def __getitem__(self, index) -> BandedStack:
        return BandedStack(self.ab[index], self.p)

    def __add__(self, other: BandedStack) -> BandedStack:
        return BandedStack(self.ab + other.ab, self.p)

    def __mul__(self, c) -> BandedStack:
        """``c * A`` for a scalar or an array of one factor per matrix ``(..., 1, 1)``."""
        return BandedStack(np.asarray(c) * self.ab, self.p)

    __rmul__ = __mul__

    def todense(self) -> np.ndarray:
        """The dense matrices ``(..., n, n)``."""
        n, p = self.ab.shape[-1], self.p
        out = np.zeros(self.shape)
        for d in range(-p, p + 1):  # d = i − j
            j = np.arange(max(0, -d), min(n, n - d))
            out[..., j + d, j] = self.ab[..., p + d, j]
        return out

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A_k x_k = b_k`` for every matrix of a one-axis stack; ``b (k, n)`` or ``(k, n, w)``."""
        from scipy.linalg import solve_banded

        p = self.p
        return np.stack([solve_banded((p, p), self.ab[k], b[k], check_finite=False)
                         for k in range(self.ab.shape[0])])
