"""The design matrix of particles against the samples of a uniform grid, as products.

The matrix A of ``least_squares.design_matrix`` (velocity of each unknown of each particle
at each sample, the unknowns packed by ``assembly.unknown_layout``) is never stored: A c is
the particles' velocity on the grid (``JetField.velocity_on_grid`` on the numba backend),
A^T r and the diagonal blocks of A^T W A are the per-particle sums of
``_grid_fit_compiled``.  All three truncate at ``cutoff_ratio(tol) * sigma_b`` with the rule
of ``design_matrix``, so they are exact transposes of each other and of that matrix.
"""

from __future__ import annotations

import numpy as np

from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec
from jetsolve.fit import _grid_fit_compiled as fit_kernels
from jetsolve.fit.least_squares import FIT_TOL, unpack_solution
from jetsolve.kernel.basis import SL_BASIS
from jetsolve.kernel.gaussian import kernel_coefficients
from jetsolve.kernel.truncation import cutoff_ratio
from jetsolve.solve.assembly import unknown_layout

__all__ = ["GRAM_BUDGET", "GridDesign"]

#: Sample visits (per particle times particles, after striding) the preconditioner may cost.
GRAM_BUDGET = 20_000_000


class GridDesign:
    """The design matrix A of particles against the samples of a grid, as products.

    The grid's axes are uniform (``GridSpec``); the adjoint relies on that to cut each
    row of samples to the chord of the particle's cutoff ball.

    Parameters
    ----------
    grid : GridSpec
    positions : (n, d); sigma : float or (n,); order : int or (n,)
    a : kernel blend; tol : relative truncation (``truncation.cutoff_ratio``)
    """

    def __init__(
        self, grid: GridSpec, positions, sigma, order, a: float = 1.0, tol: float = FIT_TOL
    ):
        q = np.asarray(positions, dtype=float)
        d = grid.dim
        if q.ndim != 2 or q.shape[1] != d or q.shape[0] == 0:
            raise ValueError(f"positions must have shape (n, {d}) with n >= 1, got {q.shape}")
        n = q.shape[0]
        self.grid, self.d, self.n, self.a, self.tol = grid, d, n, float(a), float(tol)
        self.positions = q
        self.sigma = np.broadcast_to(np.asarray(sigma, float), (n,)).copy()
        self.order = np.broadcast_to(np.asarray(order, int), (n,)).copy()
        self.layout = unknown_layout(self.order, d)
        self.with_mu = bool(np.any(self.order == 1))
        F = d * d - 1 if self.with_mu else 0
        self.width = d + F  # unknowns per particle in the padded (n, width) form
        self.axes = [grid.axis(k) for k in range(d)]
        self._axes3 = [np.ascontiguousarray(ax) for ax in self.axes] + (
            [np.zeros(1)] if d == 2 else []
        )
        self._q3 = np.zeros((n, 3))
        self._q3[:, :d] = q
        s, ac = kernel_coefficients(self.sigma, d, self.a)
        self._s, self._ac = np.ascontiguousarray(s, float), np.ascontiguousarray(ac, float)
        radius = cutoff_ratio(self.tol) * self.sigma
        self._rc2 = radius**2
        self._lo = np.zeros((n, 3), dtype=np.int64)
        self._hi = np.ones((n, 3), dtype=np.int64)
        for k, ax in enumerate(self.axes):
            self._lo[:, k] = np.searchsorted(ax, q[:, k] - radius, side="left")
            self._hi[:, k] = np.searchsorted(ax, q[:, k] + radius, side="right")
        self._E3 = np.zeros((F, 3, 3))
        if F:
            self._E3[:, :d, :d] = SL_BASIS[d]
        idx = self.layout.offsets[:, None] + np.arange(self.width)
        self._valid = np.arange(self.width)[None, :] < self.layout.sizes[:, None]
        self._index = idx[self._valid]

    # -- packing -------------------------------------------------------------

    def padded(self, c) -> np.ndarray:
        """The unknown vector as (n, width), zeros in the mu slots of 0-jets."""
        out = np.zeros((self.n, self.width))
        out[self._valid] = np.asarray(c, float)[self._index]
        return out

    def packed(self, C) -> np.ndarray:
        c = np.empty(self.layout.total)
        c[self._index] = C[self._valid]
        return c

    def field(self, c, backend: str = "numba") -> JetField:
        momenta, mu = unpack_solution(np.asarray(c, float), self.layout, self.order, self.d)
        return JetField(
            self.positions,
            momenta,
            mu if self.with_mu else None,
            self.sigma,
            a=self.a,
            tol=self.tol,
            backend=backend,
        )

    # -- products ------------------------------------------------------------

    def matvec(self, c) -> np.ndarray:
        """A c: velocity at the grid samples, shape (*resolution, d)."""
        return self.field(c).velocity_on_grid(self.axes)

    def rmatvec(self, r) -> np.ndarray:
        """A^T r for r of shape (*resolution, d) (or its ravel): the unknown vector."""
        r = np.asarray(r, float).reshape(*self.grid.resolution, self.d)
        if self.d == 2:
            r3 = np.zeros((*self.grid.resolution, 1, 3))
            r3[:, :, 0, :2] = r
        else:
            r3 = np.ascontiguousarray(r)
        P, G = fit_kernels.adjoint(
            *self._axes3,
            self._q3,
            self._s,
            self._ac,
            self._rc2,
            self._lo,
            self._hi,
            r3,
            self.with_mu,
        )
        C = np.zeros((self.n, self.width))
        C[:, : self.d] = P[:, : self.d]
        if self.with_mu:
            C[:, self.d :] = np.einsum("fjk,bjk->bf", self._E3, G)
        return self.packed(C)

    def gram_stride(self, weights=None) -> int:
        """Sample stride per axis that keeps ``gram_blocks`` within ``GRAM_BUDGET`` visits."""
        visits = float(np.prod(np.maximum(self._hi - self._lo, 1), axis=1).sum())
        cost = visits * (self.width / 3.0) ** 2
        stride = int(np.ceil((cost / GRAM_BUDGET) ** (1.0 / self.d))) if cost > GRAM_BUDGET else 1
        # keep a few samples per sigma so the strided sums still resemble the full ones
        finest = max(1, int(np.floor(self.sigma.min() / float(self.grid.spacing.max()))))
        return max(1, min(stride, finest))

    def gram_blocks(self, weights=None, stride: int = 1) -> np.ndarray:
        """Diagonal blocks of A^T W A, (n, width, width), estimated on every stride-th sample."""
        w = (
            np.ones(self.grid.resolution)
            if weights is None
            else np.asarray(weights, float).reshape(self.grid.resolution)
        )
        w3 = np.ascontiguousarray(w[:, :, None] if self.d == 2 else w)
        blocks = fit_kernels.gram_blocks(
            *self._axes3,
            self._q3,
            self._s,
            self._ac,
            self._rc2,
            self._lo,
            self._hi,
            w3,
            stride,
            self.d,
            self._E3,
        )
        blocks *= float(stride) ** self.d
        if self.with_mu:  # 0-jets among 1-jets: identity on their (unused) mu slots
            zero = ~self._valid
            rows = np.flatnonzero(zero.any(axis=1))
            for b in rows:
                m = zero[b]
                blocks[b][m, :] = 0.0
                blocks[b][:, m] = 0.0
                blocks[b][m, m] = 1.0
        return blocks
