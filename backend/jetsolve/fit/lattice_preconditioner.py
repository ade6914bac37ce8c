"""The lattice FFT preconditioner of the matrix-free fit, for particles on a regular lattice."""

from __future__ import annotations

import numpy as np

from jetsolve.fit.grid_design import GridDesign

__all__ = ["LatticePreconditioner", "lattice_counts"]


class LatticePreconditioner:
    """M^-1 = (S + shift I)^-1 with S the normal matrix of an infinite lattice: a convolution.

    For particles on a full regular lattice with one sigma and order, A^T W A is nearly
    block-Toeplitz: the coupling of two particles depends on their offset only (the sample
    grid is uniform and the kernel shift-invariant), except near the boundary.  The stencil
    is the column of A^T W A of the particle nearest the lattice centre (a product over its
    neighbours only); made periodic on the lattice it is diagonalised by the FFT, one
    width x width Hermitian block per frequency, inverted with its eigenvalues clipped below
    at ``CLIP`` times the largest (the kernel's high frequencies are nearly null).  Like the
    block-Jacobi it replaces, it steers the iteration only.
    """

    #: Eigenvalue floor relative to the largest: a much lower floor chases the near-null modes
    #: and stalls the iteration at once, a higher one preconditions less.
    CLIP = 1e-2

    def __init__(self, design: GridDesign, counts, inverse):
        self.design, self.counts, self.inverse = design, tuple(counts), inverse

    @classmethod
    def build(cls, design: GridDesign, weights, shift: float):
        counts = lattice_counts(design.positions)
        if (
            counts is None
            or np.ptp(design.sigma) > 1e-12 * design.sigma.max()
            or np.ptp(design.order) != 0
        ):
            return None
        d, width = design.d, design.width
        centre = int(np.ravel_multi_index(tuple(c // 2 for c in counts), counts))
        q = design.positions
        reach = 2.0 * float(np.sqrt(design._rc2[centre])) + float(design.grid.spacing.max())
        near = np.flatnonzero(np.all(np.abs(q - q[centre]) <= reach, axis=1))
        local = GridDesign(
            design.grid, q[near], design.sigma[near], design.order[near], a=design.a, tol=design.tol
        )
        me = int(np.flatnonzero(near == centre)[0])
        S = np.zeros((*counts, width, width))
        w = (
            None
            if weights is None
            else np.asarray(weights, float).reshape(design.grid.resolution)[..., None]
        )
        for j in range(width):
            e = np.zeros((local.n, width))
            e[me, j] = 1.0
            u = local.matvec(local.packed(e))
            col = local.padded(local.rmatvec(u if w is None else u * w))  # (len(near), width)
            full = np.zeros((design.n, width))
            full[near] = col
            S[..., :, j] = full.reshape(*counts, width)
        axes = tuple(range(d))
        S = np.roll(
            S, tuple(-(c // 2) for c in counts), axis=axes
        )  # the centre particle to the origin
        symbol = np.fft.fftn(S, axes=axes)
        symbol = 0.5 * (symbol + np.conj(np.swapaxes(symbol, -1, -2)))
        lam, vec = np.linalg.eigh(symbol)
        lam = np.maximum(lam + shift, cls.CLIP * float(lam.max()))
        inverse = np.einsum("...ik,...k,...jk->...ij", vec, 1.0 / lam, np.conj(vec))
        return cls(design, counts, inverse)

    def apply(self, s_vec) -> np.ndarray:
        d = self.design.d
        R = np.fft.fftn(
            self.design.padded(s_vec).reshape(*self.counts, self.design.width), axes=tuple(range(d))
        )
        Z = np.fft.ifftn(np.einsum("...ij,...j->...i", self.inverse, R), axes=tuple(range(d))).real
        return self.design.packed(Z.reshape(self.design.n, self.design.width))


def lattice_counts(positions):
    """Counts per axis when ``positions`` are a full regular lattice in 'ij' order, else None."""
    q = np.asarray(positions, float)
    n, d = q.shape
    axes = []
    for k in range(d):
        u = np.unique(np.round(q[:, k], 9))
        if u.size > 2 and np.ptp(np.diff(u)) > 1e-6 * (u[-1] - u[0]):
            return None
        axes.append(u)
    counts = tuple(u.size for u in axes)
    if int(np.prod(counts)) != n or min(counts) < 2:
        return None
    mesh = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    return (
        counts if np.allclose(mesh, q, rtol=0, atol=1e-6 * (float(np.abs(q).max()) + 1)) else None
    )
