"""Particles binned into a cell grid, and the cell rows within reach of a box of points.

Particles are binned in cubic cells of side radius_max / ``CELL_SUBDIVISION`` and sorted so
that a row of cells (a run along x) is one contiguous range of the particle table (a
structure of arrays: one column per particle).  A box of points then finds its candidate
particles as a few ranges of that table (``_ranges``: rows pruned by their distance to the
box) and copies those within their own radius of the box into one contiguous list
(``_gather``).  The pair (point, b) is dropped when |x| > radius_b, the rule of
``jet_field`` (``truncation.cutoff_ratio(tol) * sigma_b``), so the bound of
``kernel.truncation`` holds unchanged.

Two dimensions are binned as three with z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from jetsolve.field._arrays import particle_arrays

__all__ = [
    "CELLS_PER_PARTICLE",
    "MIN_CELL_LIMIT",
    "ParticleBins",
    "bin_particles",
    "group_dim",
    "plane_groups",
    "_box_gap",
    "_cell_span",
    "_gather",
    "_grow_to_limit_jit",
    "_ranges",
]

#: Cells per cutoff radius (cell side = radius_max / CELL_SUBDIVISION).
CELL_SUBDIVISION = 3
#: The cell grid never has more cells than this many per particle (plus a floor).
CELLS_PER_PARTICLE = 8
MIN_CELL_LIMIT = 4096

# Rows of the particle table (structure of arrays, sorted by cell).
_QX, _PX, _S, _AC, _RC2, _MU = 0, 3, 6, 7, 8, 9
_ROWS_P = 9
_ROWS_MU = 18


@dataclass(frozen=True, eq=False)
class ParticleBins:
    """Particles sorted into a cell grid, ready for the compiled kernels.

    Attributes
    ----------
    table : ndarray, shape (9, n) or (18, n)
        Rows q (3), p (3), s, a c, radius^2, and mu row-major (9) for 1-jets,
        columns sorted by cell (2D data padded with z = 0).
    start : ndarray, shape (ncells + 1,)
        Particles of cell c are columns ``start[c]:start[c + 1]``.
    origin : ndarray, shape (3,)
    cell : float
        Cell side.
    shape : ndarray, shape (3,)
        Cells per axis (x fastest in the linear cell index).
    reach : float
        Largest cutoff radius (inf: no truncation).
    dim : int
        Dimension of the original data (2 or 3).
    """

    table: np.ndarray
    start: np.ndarray
    origin: np.ndarray
    cell: float
    shape: np.ndarray
    reach: float
    dim: int

    @property
    def n(self) -> int:
        return self.table.shape[1]

    @property
    def has_mu(self) -> bool:
        return self.table.shape[0] == _ROWS_MU


def bin_particles(positions, momenta, mu, s, ac, radius) -> ParticleBins:
    """Sort particles into cells of side ``max(radius) / CELL_SUBDIVISION``.

    Parameters
    ----------
    positions, momenta : array_like, shape (n, d), d in {2, 3}
    mu : array_like, shape (n, d, d), or None for 0-jets
    s, ac : array_like, shape (n,)
        Kernel coefficients ``1 / sigma^2`` and ``a * 2 s / (d - 1)``
        (``kernel.gaussian.kernel_coefficients``).
    radius : array_like, shape (n,)
        Cutoff radius per particle (> 0; inf keeps every pair).

    Returns
    -------
    ParticleBins
    """
    q, p, mu = particle_arrays(positions, momenta, mu)
    n, d = q.shape
    coeffs = {}
    for name, value in (("s", s), ("ac", ac), ("radius", radius)):
        arr = np.asarray(value, dtype=float)
        if arr.shape not in ((), (n,)):
            raise ValueError(f"{name} must be a number or have shape ({n},), got {arr.shape}")
        coeffs[name] = np.broadcast_to(arr, (n,))
    if np.any(~(coeffs["radius"] > 0)):
        raise ValueError(
            f"radius must be > 0 for every particle, got min {float(coeffs['radius'].min())}"
        )

    table = np.zeros((_ROWS_MU if mu is not None else _ROWS_P, n))
    table[_QX : _QX + d] = q.T
    table[_PX : _PX + d] = p.T
    table[_S] = coeffs["s"]
    table[_AC] = coeffs["ac"]
    table[_RC2] = coeffs["radius"] ** 2
    if mu is not None:
        mu3 = np.zeros((n, 3, 3))
        mu3[:, :d, :d] = mu
        table[_MU:] = mu3.reshape(n, 9).T

    reach = float(coeffs["radius"].max()) if n else 1.0
    if n == 0 or not np.isfinite(reach):
        origin, cell, shape = np.zeros(3), 1.0, np.ones(3, dtype=np.int64)
        cell_of = np.zeros(n, dtype=np.int64)
    else:
        origin, cell, shape = _cell_grid(table[_QX : _QX + 3].T, reach, n)
        c = np.floor((table[_QX : _QX + 3].T - origin) / cell).astype(np.int64)
        c = np.clip(c, 0, shape - 1)
        cell_of = (c[:, 2] * shape[1] + c[:, 1]) * shape[0] + c[:, 0]
    order = np.argsort(cell_of, kind="stable")
    start = np.searchsorted(cell_of[order], np.arange(int(np.prod(shape)) + 1)).astype(np.int64)
    return ParticleBins(
        table=np.ascontiguousarray(table[:, order]),
        start=start,
        origin=origin,
        cell=float(cell),
        shape=shape,
        reach=reach,
        dim=d,
    )


def _cell_grid(q3, reach, n):
    """Origin, cell side and cells per axis covering the points q3 (n, 3)."""
    lo = q3.min(axis=0)
    extent = q3.max(axis=0) - lo
    limit = max(MIN_CELL_LIMIT, CELLS_PER_PARTICLE * n)
    cell = _grow_to_limit(extent, reach / CELL_SUBDIVISION, limit)
    return lo, cell, np.floor(extent / cell).astype(np.int64) + 1


def _grow_to_limit(extent, side, limit):
    """Smallest side = side * 1.25^k (or faster) with prod(floor(extent / side) + 1) <= limit."""
    while True:
        log_cells = 0.0
        for a in range(3):
            log_cells += np.log(np.floor(extent[a] / side) + 1.0)
        if log_cells <= np.log(limit):
            return side
        side *= max(1.25, np.exp((log_cells - np.log(limit)) / 3.0))


_grow_to_limit_jit = njit(cache=True)(_grow_to_limit)


def group_dim(groups) -> tuple[list[ParticleBins], int]:
    """``groups`` as a list and their common dimension (ValueError if empty or mixed)."""
    groups = list(groups)
    if not groups:
        raise ValueError("groups must hold at least one ParticleBins")
    d = groups[0].dim
    if any(g.dim != d for g in groups):
        raise ValueError(f"groups must share one dimension, got {[g.dim for g in groups]}")
    return groups, d


def plane_groups(groups) -> list[ParticleBins]:
    """2D ``groups`` as the tensor-grid kernel sums them: 3D particles at (x, 0, y), binned anew."""
    return [_swapped_yz(g) for g in groups]


def _swapped_yz(bins: ParticleBins) -> ParticleBins:
    """The particles of 2D ``bins`` as 3D ones at (x, 0, y) (``plane_groups``)."""
    T = bins.table
    swap = [0, 2, 1]
    mu = None
    if bins.has_mu:
        mu = T[_MU:].T.reshape(-1, 3, 3)[:, swap][:, :, swap]
    return bin_particles(
        T[_QX : _QX + 3].T[:, swap],
        T[_PX : _PX + 3].T[:, swap],
        mu,
        T[_S],
        T[_AC],
        np.sqrt(T[_RC2]),
    )


@njit(cache=True)
def _cell_span(a, b, origin, cell, count):
    """Cells [lo, hi] along one axis that meet the interval [a, b] (may be empty)."""
    lo = min(max((a - origin) / cell, -1.0), float(count))
    hi = min(max((b - origin) / cell, -1.0), float(count))
    return max(0, np.int64(np.floor(lo))), min(count - 1, np.int64(np.floor(hi)))


@njit(cache=True)
def _box_gap(lo, hi, origin, cell, c):
    """Distance along one axis between [lo, hi] and the slab of cell c (0 if they meet)."""
    left = origin + c * cell
    return max(0.0, left - hi, lo - (left + cell))


@njit(cache=True)
def _ranges(box, reach, start, origin, cell, shape):
    """Particle ranges [lo, hi) of the cell rows within reach of a box (3, 2).

    A row is a run of cells along x; rows and their x extent are pruned with
    the distance from the box to the row's cells.  Returns (lo, hi, count).
    """
    nx = shape[0]
    ny = shape[1]
    nz = shape[2]
    reach2 = reach * reach
    z_lo, z_hi = _cell_span(box[2, 0] - reach, box[2, 1] + reach, origin[2], cell, nz)
    y_lo, y_hi = _cell_span(box[1, 0] - reach, box[1, 1] + reach, origin[1], cell, ny)
    cap = max(0, z_hi - z_lo + 1) * max(0, y_hi - y_lo + 1)
    lo = np.empty(cap, dtype=np.int64)
    hi = np.empty(cap, dtype=np.int64)
    count = 0
    for cz in range(z_lo, z_hi + 1):
        gz = _box_gap(box[2, 0], box[2, 1], origin[2], cell, cz)
        rem_z = reach2 - gz * gz
        if rem_z < 0.0:
            continue
        for cy in range(y_lo, y_hi + 1):
            gy = _box_gap(box[1, 0], box[1, 1], origin[1], cell, cy)
            rem = rem_z - gy * gy
            if rem < 0.0:
                continue
            half = np.sqrt(rem)
            x_lo, x_hi = _cell_span(box[0, 0] - half, box[0, 1] + half, origin[0], cell, nx)
            if x_lo > x_hi:
                continue
            base = (cz * ny + cy) * nx
            a = start[base + x_lo]
            b = start[base + x_hi + 1]
            if b > a:
                lo[count] = a
                hi[count] = b
                count += 1
    return lo, hi, count


@njit(cache=True)
def _gather(T, box, lo, hi, count):
    """Copy the columns of T in the ranges whose particle is within its radius of box."""
    total = 0
    for r in range(count):
        total += hi[r] - lo[r]
    buf = np.empty((T.shape[0], total))
    k = 0
    for r in range(count):
        for j in range(lo[r], hi[r]):
            g0 = max(0.0, box[0, 0] - T[0, j], T[0, j] - box[0, 1])
            g1 = max(0.0, box[1, 0] - T[1, j], T[1, j] - box[1, 1])
            g2 = max(0.0, box[2, 0] - T[2, j], T[2, j] - box[2, 1])
            if g0 * g0 + g1 * g1 + g2 * g2 <= T[_RC2, j]:
                for row in range(T.shape[0]):
                    buf[row, k] = T[row, j]
                k += 1
    return buf, k
