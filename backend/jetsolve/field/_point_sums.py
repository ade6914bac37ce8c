"""Compiled pair sums at scattered points: points grouped in tiles, parallel over the tiles.

Points are grouped in tiles of side radius_max / ``TILE_SUBDIVISION``: for a tile of at
least ``MIN_TILE_POINTS`` points, the particles within their radius of the tile's bounding
box are copied into one contiguous candidate list (``_cells._ranges`` and ``_gather``) and
each point runs one long vectorised loop over it (``_pair_loops``), the exact cutoff
applied per pair by a mask; isolated points walk the pruned cell rows directly, or, over a
small compact table (``small_compact_table``), run that masked loop over the whole of it.
Without truncation every point runs over the whole table, in blocks of ``POINT_BLOCK``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from jetsolve.field._cells import MIN_CELL_LIMIT, _gather, _grow_to_limit_jit, _ranges, group_dim
from jetsolve.field._pair_loops import _KIND_MU_V, _KIND_MU_VG, _KIND_P_V, _KIND_P_VG, _run
from jetsolve.field._threads import one_caller

__all__ = ["MIN_TILE_POINTS", "PairSums", "evaluate", "small_compact_table"]

#: Points per parallel work item of the untruncated (dense) loop.
POINT_BLOCK = 32
#: Points are grouped in cubic tiles of side radius_max / TILE_SUBDIVISION ...
TILE_SUBDIVISION = 6
#: ... and a tile with at least this many points shares one gathered candidate list
#: (tiles are cut into pieces of at most MAX_TILE_POINTS points, the parallel work items).
MIN_TILE_POINTS = 8
MAX_TILE_POINTS = 512
#: An isolated point (in a tile of fewer than MIN_TILE_POINTS) runs one vectorised loop over
#: the whole table, the cutoff applied per pair, instead of one short loop per cell row, when
#: the table holds at most SMALL_TABLE particles and a ball of the cutoff radius covers
#: SMALL_TABLE_SHARE of the particles' cells or more (most pairs are then within reach anyway,
#: and one long loop costs less than many short ones).
SMALL_TABLE = 512
SMALL_TABLE_SHARE = 0.25


class PairSums(NamedTuple):
    """Velocity (m, d) and, if asked for, gradient (m, d, d) (else None)."""

    velocity: np.ndarray
    gradient: np.ndarray | None


def evaluate(groups, points, with_gradient: bool) -> PairSums:
    """Sum the pair contributions of every group of binned particles at points.

    Parameters
    ----------
    groups : sequence of ParticleBins
        All of the same dimension d (e.g. the 0-jets and the 1-jets of a field).
    points : array_like, shape (m, d)
    with_gradient : bool

    Returns
    -------
    PairSums
        Non-finite points get NaN.
    """
    groups, d = group_dim(groups)
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != d:
        raise ValueError(f"points must have shape (m, {d}), got {x.shape}")
    m = x.shape[0]
    x3 = np.zeros((m, 3))
    x3[:, :d] = x
    width = 12 if with_gradient else 3
    out = np.zeros((m, width))
    if m:
        with one_caller():
            for g in groups:
                if g.n == 0:
                    continue
                kind = (
                    (_KIND_MU_VG if with_gradient else _KIND_MU_V)
                    if g.has_mu
                    else (_KIND_P_VG if with_gradient else _KIND_P_V)
                )
                _sum_at_points(x3, g.table, g.start, g.origin, g.cell, g.shape, g.reach, kind, out)
    velocity = np.ascontiguousarray(out[:, :d])
    gradient = (
        np.ascontiguousarray(out[:, 3:].reshape(m, 3, 3)[:, :d, :d]) if with_gradient else None
    )
    return PairSums(velocity, gradient)


@njit(cache=True)
def small_compact_table(n, reach, cell, shape):
    """True when an isolated point should loop over the whole table (``SMALL_TABLE``):
    at most SMALL_TABLE particles, and a ball of radius reach covers SMALL_TABLE_SHARE of
    their cells or more (a disc when the cells form one plane, as in 2D)."""
    ratio = reach / cell
    ball = np.pi * ratio**2 if shape[2] == 1 else 4.0 / 3.0 * np.pi * ratio**3
    return n <= SMALL_TABLE and ball >= SMALL_TABLE_SHARE * (shape[0] * shape[1] * shape[2])


@njit(cache=True)
def _group_points(points, finite, side):
    """Sort finite points by cubic tiles of the given side: (order, tile starts)."""
    m = points.shape[0]
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for i in range(m):
        if finite[i]:
            for a in range(3):
                lo[a] = min(lo[a], points[i, a])
                hi[a] = max(hi[a], points[i, a])
    limit = max(MIN_CELL_LIMIT, m)
    extent = np.zeros(3)
    for a in range(3):
        if hi[a] >= lo[a]:
            extent[a] = hi[a] - lo[a]
    side = _grow_to_limit_jit(extent, side, limit)
    shape = np.ones(3, dtype=np.int64)
    for a in range(3):
        shape[a] = np.int64(np.floor(extent[a] / side)) + 1
    ntiles = shape[0] * shape[1] * shape[2]
    key = np.empty(m, dtype=np.int64)
    counts = np.zeros(ntiles + 1, dtype=np.int64)
    for i in range(m):
        if finite[i]:
            c0 = min(np.int64((points[i, 0] - lo[0]) / side), shape[0] - 1)
            c1 = min(np.int64((points[i, 1] - lo[1]) / side), shape[1] - 1)
            c2 = min(np.int64((points[i, 2] - lo[2]) / side), shape[2] - 1)
            key[i] = (c2 * shape[1] + c1) * shape[0] + c0
            counts[key[i] + 1] += 1
    for c in range(ntiles):
        counts[c + 1] += counts[c]
    fill = counts[:-1].copy()
    order = np.empty(counts[ntiles], dtype=np.int64)
    for i in range(m):
        if finite[i]:
            order[fill[key[i]]] = i
            fill[key[i]] += 1
    return order, counts


@njit(cache=True, parallel=True)
def _sum_at_points(points, T, start, origin, cell, shape, reach, kind, out):
    m = points.shape[0]
    finite = np.empty(m, dtype=np.bool_)
    for i in range(m):
        finite[i] = (
            np.isfinite(points[i, 0]) and np.isfinite(points[i, 1]) and np.isfinite(points[i, 2])
        )
        if not finite[i]:
            for c in range(out.shape[1]):
                out[i, c] = np.nan
    if not np.isfinite(reach):  # no truncation: every point meets every particle
        blocks = (m + POINT_BLOCK - 1) // POINT_BLOCK
        for blk in prange(blocks):
            for i in range(blk * POINT_BLOCK, min(m, (blk + 1) * POINT_BLOCK)):
                if finite[i]:
                    _run(kind, points[i, 0], points[i, 1], points[i, 2], T, 0, T.shape[1], out, i)
        return
    order, tiles = _group_points(points, finite, reach / TILE_SUBDIVISION)
    whole_table = small_compact_table(T.shape[1], reach, cell, shape)
    # work items: tiles cut into pieces of at most MAX_TILE_POINTS points
    n_pieces = 0
    for tile in range(tiles.size - 1):
        n_pieces += (tiles[tile + 1] - tiles[tile] + MAX_TILE_POINTS - 1) // MAX_TILE_POINTS
    piece_lo = np.empty(n_pieces, dtype=np.int64)
    piece_hi = np.empty(n_pieces, dtype=np.int64)
    w = 0
    for tile in range(tiles.size - 1):
        for a in range(tiles[tile], tiles[tile + 1], MAX_TILE_POINTS):
            piece_lo[w] = a
            piece_hi[w] = min(a + MAX_TILE_POINTS, tiles[tile + 1])
            w += 1
    for piece in prange(n_pieces):
        a = piece_lo[piece]
        b = piece_hi[piece]
        if b - a >= MIN_TILE_POINTS:
            # one candidate list for the tile, copied contiguous: long vector loops
            box = np.empty((3, 2))
            for ax in range(3):
                box[ax, 0] = np.inf
                box[ax, 1] = -np.inf
            for k in range(a, b):
                for ax in range(3):
                    box[ax, 0] = min(box[ax, 0], points[order[k], ax])
                    box[ax, 1] = max(box[ax, 1], points[order[k], ax])
            lo, hi, count = _ranges(box, reach, start, origin, cell, shape)
            buf, n_buf = _gather(T, box, lo, hi, count)
            for k in range(a, b):
                i = order[k]
                _run(kind, points[i, 0], points[i, 1], points[i, 2], buf, 0, n_buf, out, i)
        else:
            box = np.empty((3, 2))
            for k in range(a, b):
                i = order[k]
                if whole_table:
                    _run(kind, points[i, 0], points[i, 1], points[i, 2], T, 0, T.shape[1], out, i)
                    continue
                for ax in range(3):
                    box[ax, 0] = points[i, ax]
                    box[ax, 1] = points[i, ax]
                lo, hi, count = _ranges(box, reach, start, origin, cell, shape)
                for r in range(count):
                    _run(kind, points[i, 0], points[i, 1], points[i, 2], T, lo[r], hi[r], out, i)
