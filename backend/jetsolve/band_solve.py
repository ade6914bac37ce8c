"""Solves of the symmetric positive definite band system of particles along curves.

Notes
-----
Band Cholesky costs ~N w^2 for N unknowns and upper bandwidth w.  Along a curve
whose distant parts come close (a helix's turns) the band is as wide as the
index gap between those parts, yet most of it is empty: the pairs along the
curve sit on the inner diagonals, the pairs across the gap on a few outer ones,
and in between the truncated kernel left only zeros.  The outer pairs are also
weak (4 sigma apart on the benchmark helix: 3e-5 of the diagonal).

So when the inner, contiguous part of the band is at most ``MAX_INNER_FRACTION``
of it, the system is solved by preconditioned conjugate gradients: the
preconditioner P is the band Cholesky factor of the inner diagonals alone
(~N w_p^2), the operator the whole band (a matrix-vector product over its
non-zero diagonals).  On the benchmark helix (2200 unknowns, w = 318, w_p = 54)
CG converges to 1e-14 in 4 iterations.  If P is not positive definite, or CG
has not converged in ``MAX_ITERATIONS``, the whole band is factorised instead:
the answer never depends on the preconditioner being good, only the time does.

The condition estimator's solves go through P^-1 on the PCG route (it needs
the order of magnitude; P^-1 M is within a few 1e-3 of the identity there).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse.linalg as spla

from .fastsum import AVAILABLE

if AVAILABLE:
    from numba import njit

#: PCG is tried when the inner part of the band is at most this fraction of its width
#: (its factor then costs at most a quarter of the whole band's).
MAX_INNER_FRACTION = 0.5
#: Trailing inner diagonals whose entries are all below this fraction of the smallest diagonal
#: entry are left to the operator (they cost the factor, not the convergence).
INNER_TRIM = 1e-6
#: PCG stops at this relative residual (2-norm).  The truncated matrix itself is only within
#: ~tol (1e-9) of the field, so ``solve_momenta`` refines every truncated solve against the
#: field; that refinement also takes this residual the rest of the way (to ~1e-14).
PCG_RTOL = 1e-10
#: Relative residual of refinement corrections: each one only has to cut the residual it
#: corrects (~tol of the targets) by this factor, and the refinement loop checks the result.
CORRECTION_RTOL = 1e-4
#: Iterations before giving up on the preconditioner (the benchmark helices need 4 to 13).
MAX_ITERATIONS = 20


def diagonal_magnitudes(band: np.ndarray) -> np.ndarray:
    """max |M[j - k, j]| over j for each diagonal offset k = 0..w, shape (w + 1,)."""
    # upper band storage: row w - k holds offset k
    if AVAILABLE and band.flags.f_contiguous:
        out = np.zeros(band.shape[0])
        _row_max_abs(band, out)
        return out[::-1]
    return np.abs(band).max(axis=1)[::-1]


def inner_width(magnitudes: np.ndarray, trim: float = INNER_TRIM) -> int:
    """Width of the contiguous non-zero inner diagonals, less a tail of negligible ones."""
    zero = np.flatnonzero(magnitudes == 0.0)
    inner = int(zero[0]) - 1 if zero.size else magnitudes.size - 1
    negligible = trim * float(magnitudes[0]) if magnitudes.size else 0.0
    while inner > 0 and magnitudes[inner] <= negligible:
        inner -= 1
    return inner


def nonzero_ranges(magnitudes: np.ndarray) -> np.ndarray:
    """Inclusive offset ranges [k0, k1] (k0 >= 1) of the non-zero off-diagonals, shape (m, 2)."""
    nonzero = np.concatenate([[False], magnitudes[1:] != 0.0, [False]])
    edges = np.flatnonzero(np.diff(nonzero.astype(np.int8)))
    return edges.reshape(-1, 2) + np.array([1, 0])  # a rise before offset k0, a fall after k1


def symmetric_band_matvec(band: np.ndarray, width: int, ranges: np.ndarray, x: np.ndarray) -> np.ndarray:
    """M x for the symmetric M in upper band storage, reading only the diagonals in ``ranges``."""
    x = np.ascontiguousarray(x, dtype=float)
    y = np.zeros_like(x)
    if AVAILABLE:
        _matvec(band, width, ranges.astype(np.int64), x, y)
        return y
    n = x.size
    y += band[width] * x
    for k0, k1 in ranges:
        for k in range(k0, min(k1, n - 1) + 1):
            d = band[width - k, k:]  # M[j - k, j] for j = k..n-1
            y[: n - k] += d * x[k:]
            y[k:] += d * x[: n - k]
    return y


def cholesky_band(band: np.ndarray) -> np.ndarray:
    """U of M = U^T U in upper band storage, computed in place (LAPACK's ``dpbtrf`` layout).

    Raises ``numpy.linalg.LinAlgError`` if M is not positive definite.  numba's
    column dot-product form is ~3x faster than LAPACK on the narrow bands of
    preconditioners (w ~ 50; LAPACK's blocked code is made for wide ones and wins there).
    """
    if not AVAILABLE:
        return la.cholesky_banded(band, lower=False, overwrite_ab=True, check_finite=False)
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
    pcg : bool
        Allow the PCG route (see module notes); False always factorises the whole band.
    """

    def __init__(self, band: np.ndarray, width: int, pcg: bool = True):
        self.band, self.width, self.n = band, width, band.shape[1]
        self._factor = None
        self._preconditioner = None
        self.iterations = 0
        self.inner = width
        if pcg and width > 0:
            magnitudes = diagonal_magnitudes(band)
            inner = inner_width(magnitudes)
            if inner <= MAX_INNER_FRACTION * width:
                try:
                    self._preconditioner = cholesky_band(np.asfortranarray(band[width - inner :]))
                    self.inner = inner
                    self._ranges = nonzero_ranges(magnitudes)
                except la.LinAlgError:
                    pass  # the inner part alone is not positive definite: factorise it all
        if self._preconditioner is None:
            self._factorise()

    @property
    def method(self) -> str:
        if self._preconditioner is not None:
            return f"banded PCG (truncated kernel, bandwidth {self.width}, preconditioner band {self.inner})"
        return f"banded Cholesky (truncated kernel, bandwidth {self.width})"

    def solve(self, b: np.ndarray, rtol: float = PCG_RTOL) -> np.ndarray:
        """M^-1 b for b of shape (N,) or (N, k); ``rtol``: PCG's relative residual (direct: exact)."""
        if self._preconditioner is not None:
            columns = b.reshape(self.n, -1)
            out = np.empty_like(columns, dtype=float)
            for c in range(columns.shape[1]):
                x = self._pcg(columns[:, c], rtol)
                if x is None:
                    break
                out[:, c] = x
            else:
                return out.reshape(b.shape)
            self._preconditioner = None  # it did not converge: no more tries
            self._factorise()
        return la.cho_solve_banded((self._factor, False), b, check_finite=False)

    @property
    def keeps_matrix(self) -> bool:
        """True on the PCG route: the band is intact and ``apply`` multiplies by it."""
        return self._preconditioner is not None

    def apply(self, x: np.ndarray) -> np.ndarray:
        """M x (only while ``keeps_matrix``: a factorisation overwrites the band)."""
        if not self.keeps_matrix:
            raise RuntimeError("the band has been factorised in place; M x is no longer available")
        return symmetric_band_matvec(self.band, self.width, self._ranges, x)

    def estimator_solve(self, b: np.ndarray) -> np.ndarray:
        """An approximate M^-1 b for the condition estimator: P^-1 b on the PCG route."""
        if self._preconditioner is not None:
            return la.cho_solve_banded((self._preconditioner, False), b, check_finite=False)
        return self.solve(b)

    def _factorise(self) -> None:
        self._factor = la.cholesky_banded(self.band, lower=False, overwrite_ab=True, check_finite=False)

    def correction_solve(self, b: np.ndarray) -> np.ndarray:
        """M^-1 b to ``CORRECTION_RTOL`` on the PCG route: a refinement step's correction."""
        return self.solve(b, CORRECTION_RTOL)

    def _pcg(self, b, rtol):
        if not np.any(b):
            return np.zeros(self.n)
        shape = (self.n, self.n)
        operator = spla.LinearOperator(shape, matvec=lambda v: symmetric_band_matvec(self.band, self.width, self._ranges, v.ravel()), dtype=float)
        factor = self._preconditioner
        inverse = spla.LinearOperator(shape, matvec=lambda v: la.cho_solve_banded((factor, False), v.ravel(), check_finite=False), dtype=float)
        count = [0]

        def step(_):
            count[0] += 1

        x, info = spla.cg(operator, b, rtol=rtol, maxiter=MAX_ITERATIONS, M=inverse, callback=step)
        self.iterations += count[0]
        return x if info == 0 and np.all(np.isfinite(x)) else None


if AVAILABLE:
    # Sums may be reassociated (vectorised dot products); results change at rounding level.
    _SUM_MATH = {"nsz", "arcp", "contract", "reassoc"}

    @njit(cache=True, fastmath=_SUM_MATH)
    def _matvec(band, width, ranges, x, y):
        # column j of the upper band holds M[j - k, j] at row width - k, so a range of offsets
        # [k0, k1] is one contiguous slice of the column against x[j - k1 : j - k0 + 1]
        # (slices with non-negative loop indices let the loops vectorise)
        n = x.size
        for j in range(n):
            xj = x[j]
            column = band[:, j]
            acc = column[width] * xj
            for r in range(ranges.shape[0]):
                k0, k1 = ranges[r, 0], min(ranges[r, 1], j)
                if k1 < k0:
                    continue
                entries = column[width - k1 : width - k0 + 1]
                xs = x[j - k1 : j - k0 + 1]
                ys = y[j - k1 : j - k0 + 1]
                for t in range(entries.size):
                    acc += entries[t] * xs[t]
                for t in range(entries.size):
                    ys[t] += entries[t] * xj
            y[j] += acc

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

    @njit(cache=True)
    def _row_max_abs(band, out):
        for j in range(band.shape[1]):
            for t in range(band.shape[0]):
                v = abs(band[t, j])
                if v > out[t]:
                    out[t] = v
