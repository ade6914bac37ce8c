"""Solves of the symmetric positive definite band system of particles along curves.

Notes
-----
Band Cholesky costs ~N w^2 for N unknowns and upper bandwidth w.  Along a curve
whose distant parts come close (a helix's turns) the band is as wide as the
index gap between those parts, yet most of it is empty: the pairs along the
curve sit on the inner diagonals, the pairs across the gap on a few outer ones,
and in between the truncated kernel left only zeros.  The outer pairs are also
weak (4 sigma apart on the benchmark helix: 3e-5 of the diagonal).

So when the inner group of diagonals (up to the first run of empty ones) is at
most ``MAX_INNER_FRACTION`` of the band, the system is solved by preconditioned
conjugate gradients: the preconditioner P is the band Cholesky factor of the
inner diagonals alone (~N w_p^2), the operator the whole band (BLAS ``dsbmv``,
~N w).  On the benchmark helix CG reaches 1e-10 in a few iterations, a refinement
correction (1e-4) in one.  If P is not positive definite, or CG
has not converged in ``MAX_ITERATIONS``, the whole band is factorised instead:
the answer never depends on the preconditioner being good, only the time does.

The condition estimator's solves go through P^-1 on the PCG route (it needs
the order of magnitude; P^-1 M is within a few 1e-3 of the identity there).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.linalg.lapack as lapack
from numba import njit
from scipy.linalg import blas

__all__ = [
    "MAX_INNER_FRACTION",
    "INNER_TRIM",
    "PCG_RTOL",
    "CORRECTION_RTOL",
    "MAX_ITERATIONS",
    "diagonal_magnitudes",
    "inner_width",
    "symmetric_band_matvec",
    "cholesky_band",
    "BandSolver",
]

#: PCG is tried when the inner part of the band is at most this fraction of its width
#: (its factor then costs at most a quarter of the whole band's).
MAX_INNER_FRACTION = 0.5
#: Trailing inner diagonals whose entries are all below this fraction of the largest diagonal
#: entry are left to the operator (they cost the factor, not the convergence).
INNER_TRIM = 1e-6
#: PCG stops at this relative residual (2-norm).  The truncated matrix itself is only within
#: ~tol (1e-9) of the field, so ``solve_momenta`` refines every truncated solve against the
#: field; that refinement also takes this residual the rest of the way (to ~1e-14).
PCG_RTOL = 1e-10
#: Relative residual of refinement corrections: each one only has to cut the residual it
#: corrects (~tol of the targets) by this factor, and the refinement loop checks the result.
CORRECTION_RTOL = 1e-4
#: Iterations before giving up on the preconditioner (the benchmark helices need fewer).
MAX_ITERATIONS = 20


def diagonal_magnitudes(band: np.ndarray) -> np.ndarray:
    """max |M[j - k, j]| over j for each diagonal offset k = 0..w, shape (w + 1,)."""
    # upper band storage: row w - k holds offset k
    out = np.zeros(band.shape[0])
    _row_max_abs(band, out)
    return out[::-1]


def inner_width(magnitudes: np.ndarray, min_gap: int, trim: float = INNER_TRIM) -> int:
    """Width of the inner group of diagonals, less a tail of negligible ones.

    The inner group ends at the first run of at least ``min_gap`` all-zero diagonals
    (a particle block's size: shorter runs of zeros occur inside the group, by symmetry,
    e.g. for particles on a straight line); without such a run it is the whole band.
    """
    inner = magnitudes.size - 1
    run = 0
    for k in range(1, magnitudes.size):
        run = run + 1 if magnitudes[k] == 0.0 else 0
        if run >= min_gap:
            inner = k - run
            break
    negligible = trim * float(magnitudes[0]) if magnitudes.size else 0.0
    while inner > 0 and magnitudes[inner] <= negligible:
        inner -= 1
    return inner


def symmetric_band_matvec(band: np.ndarray, width: int, x: np.ndarray) -> np.ndarray:
    """M x for the symmetric M in upper band storage (BLAS dsbmv: faster than a hand-written
    loop that skips the band's empty diagonals)."""
    return blas.dsbmv(width, 1.0, band, x, lower=0)


def cholesky_band(band: np.ndarray) -> np.ndarray:
    """U of M = U^T U in upper band storage, computed in place (LAPACK's ``dpbtrf`` layout).

    Raises ``numpy.linalg.LinAlgError`` if M is not positive definite.  numba's
    column dot-product form is faster than LAPACK on the narrow bands of preconditioners
    (LAPACK's blocked code is made for wide ones; the whole band is factorised by LAPACK).
    """
    info = _cholesky(band)
    if info:
        raise la.LinAlgError(f"{info}-th leading minor not positive definite")
    return band


class BandSolver:
    """Solves with an SPD matrix in LAPACK upper band storage (``band`` may be overwritten).

    Parameters
    ----------
    band : ndarray, shape (width + 1, N), Fortran order
    width : int
    min_gap : int
        Unknowns of the largest particle (see ``inner_width``).
    pcg : bool
        Allow the PCG route (see module notes); False always factorises the whole band.
    inner : int, optional
        The inner group's width if the caller knows it (``assembly.inner_group``, from the
        pairs): only those diagonals are then scanned, to trim negligible ones.
    """

    def __init__(
        self, band: np.ndarray, width: int, min_gap: int, pcg: bool = True, inner: int | None = None
    ):
        self.band, self.width, self.n = band, width, band.shape[1]
        self._factor = None
        self._preconditioner = None
        self.iterations = 0
        self.inner = width
        if pcg and width > 0 and (inner is None or inner <= MAX_INNER_FRACTION * width):
            magnitudes = diagonal_magnitudes(band if inner is None else band[width - inner :])
            inner = inner_width(magnitudes, min_gap)
            if inner <= MAX_INNER_FRACTION * width:
                try:
                    self._preconditioner = cholesky_band(np.asfortranarray(band[width - inner :]))
                    self.inner = inner
                except la.LinAlgError:
                    pass  # the inner part alone is not positive definite: factorise it all
        if self._preconditioner is None:
            self._factorise()

    @property
    def method(self) -> str:
        if self._preconditioner is not None:
            return (
                f"banded PCG (truncated kernel, bandwidth {self.width}, "
                f"preconditioner band {self.inner})"
            )
        return f"banded Cholesky (truncated kernel, bandwidth {self.width})"

    def solve(self, b: np.ndarray, rtol: float = PCG_RTOL) -> np.ndarray:
        """M^-1 b for b of shape (N,) or (N, k).

        ``rtol`` is the relative residual PCG stops at; a direct factor solves exactly.
        """
        if self._preconditioner is not None:
            columns = b.reshape(self.n, -1)
            out = np.empty_like(columns, dtype=float)
            for c in range(columns.shape[1]):
                done = self._pcg(columns[:, c], rtol)
                if done is None:
                    break
                out[:, c] = done[0]
            else:
                return out.reshape(b.shape)
            self._preconditioner = None  # it did not converge: no more tries
            self._factorise()
        return la.cho_solve_banded((self._factor, False), b, check_finite=False)

    def estimator_solve(self, b: np.ndarray) -> np.ndarray:
        """An approximate M^-1 b for the condition estimator: P^-1 b on the PCG route."""
        if self._preconditioner is not None:
            return self._precondition(b)
        return self.solve(b)

    def _factorise(self) -> None:
        self._factor = la.cholesky_banded(
            self.band, lower=False, overwrite_ab=True, check_finite=False
        )

    def correction(self, b: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """A refinement step's correction x ~ M^-1 b (to ``CORRECTION_RTOL`` on the PCG route)
        and M x, which PCG has at hand (b minus its residual), or None from a direct factor."""
        if self._preconditioner is not None:
            done = self._pcg(b, CORRECTION_RTOL)
            if done is not None:
                x, r = done
                return x, b - r
        return self.solve(b), None

    def _pcg(self, b, rtol):
        """Preconditioned CG (Saad, Algorithm 9.1): (x, b - M x), or None unless it reaches
        ``rtol`` in MAX_ITERATIONS.

        Written out rather than scipy.sparse.linalg.cg: this system takes a few iterations,
        and scipy's set-up (two LinearOperators, argument checks) costs about as much as one.
        """
        norm_b = float(np.linalg.norm(b))
        if norm_b == 0.0:
            return np.zeros(self.n), np.zeros(self.n)
        x = np.zeros(self.n)
        r = np.array(b, dtype=float)
        z = self._precondition(r)
        p = z.copy()
        rz = float(r @ z)
        for _ in range(MAX_ITERATIONS):
            q = symmetric_band_matvec(self.band, self.width, p)
            alpha = rz / float(p @ q)
            x += alpha * p
            r -= alpha * q
            self.iterations += 1
            if not np.isfinite(alpha):
                return None
            if float(np.linalg.norm(r)) <= rtol * norm_b:
                return x, r
            z = self._precondition(r)
            rz, rz_old = float(r @ z), rz
            p *= rz / rz_old
            p += z
        return None

    def _precondition(self, r):
        z, info = lapack.dpbtrs(self._preconditioner, r, lower=0)
        if info:
            raise ValueError(f"dpbtrs: illegal argument {-info}")
        return z


# Sums may be reassociated (vectorised dot products); results change at rounding level.
_SUM_MATH = {"nsz", "arcp", "contract", "reassoc"}


@njit(cache=True, fastmath=_SUM_MATH)
def _cholesky(band):
    # left-looking: U[i, j] = (M[i, j] - U[lo:i, i] . U[lo:i, j]) / U[i, i], lo = max(0, j - w);
    # in band storage both are contiguous column slices (U[m, i] = band[w + m - i, i])
    w = band.shape[0] - 1
    for j in range(band.shape[1]):
        lo = max(0, j - w)
        column = band[:, j]
        for i in range(lo, j):
            u = band[w + lo - i : w, i]
            v = column[w + lo - j : w + i - j]
            acc = 0.0
            for t in range(u.size):
                acc += u[t] * v[t]
            column[w + i - j] = (column[w + i - j] - acc) / band[w, i]
        v = column[w + lo - j : w]
        acc = 0.0
        for t in range(v.size):
            acc += v[t] * v[t]
        pivot = column[w] - acc
        if not pivot > 0.0:
            return j + 1
        column[w] = np.sqrt(pivot)
    return 0


@njit(cache=True, fastmath=_SUM_MATH)
def _row_max_abs(band, out):
    for j in range(band.shape[1]):
        column = band[:, j]
        for t in range(column.size):
            out[t] = max(out[t], abs(column[t]))
