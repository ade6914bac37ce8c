"""Compiled (numba) pair sums for jet fields: a cell list, parallel over point tiles.

The maths is the one of ``field._pair_terms`` (see ``field.py`` Notes)::

    u_i(x)    = sum_b  phi_b B_i,   B = e0 (p + 2 s w) + x D - a c (v - 2 w)
    grad_il   = sum_b  phi_b [ a c x_i (p_l + 2 s (w_l + v_l)) - x_l R_i
                               + (2 a c + 2 s e0) mu_il - a c mu_li + delta_il D ]

with x = point - q_b, r^2 = |x|^2, phi = exp(-s r^2), e0 = 1 - a c r^2,
w = mu x, v = mu^T x, t = trace(mu), D = a c (x.p - t + 2 s x.w) and
R = 2 a c (p + 2 s w) + 2 s B.  These are the same terms as in ``field.py``,
regrouped; 0-jets (mu = 0) use a kernel without the mu terms.

Two dimensions are computed as three with z = 0 (every 2D term is the 3D term
with x_z = p_z = mu_z. = mu_.z = 0; only a c = 2 a s / (d - 1) depends on d, and
it is computed per particle with the true d), so one compiled kernel serves both.

Truncation is the rule of ``field.py``: the pair (point, b) is dropped when
|x| > radius_b (``truncation.cutoff_ratio(tol) * sigma_b``), so the bound of
``truncation.py`` holds unchanged.  Particles are binned in cubic cells of side
radius_max / ``CELL_SUBDIVISION`` and sorted so that a row of cells (a run along
x) is one contiguous range of the particle table.  Points are grouped in tiles
of side radius_max / ``TILE_SUBDIVISION``: for a tile of at least
``MIN_TILE_POINTS`` points, the particles within their radius of the tile's
bounding box are copied into one contiguous candidate list (cell rows pruned by
their distance to the box) and each point runs one long vectorised loop over
it, the exact cutoff applied per pair by a mask; isolated points walk the
pruned cell rows directly, or, over a small compact table
(``small_compact_table``), run that masked loop over the whole of it.  ``grid_velocity`` does the same per tile of a
tensor grid and factors the Gaussian into per-axis exponentials.

The exponential is written out (``_exp_neg``) so that the loop over particles
vectorises: exp(-y) = 2^k exp(f) with k = round(-y / ln 2), a Cody-Waite
reduction f = -y - k ln 2 (|f| <= ln 2 / 2, ln 2 split in two so k ln2_hi is
exact) and the degree-13 Taylor polynomial of exp(f), whose truncation error is
below (ln 2 / 2)^14 / 14! e^(ln 2 / 2) = 5.9e-18.  Rounding in the Horner
evaluation brings the relative error to about one ulp; ``EXP_REL_ERROR`` is the
bound the tests check over [0, 708].  For y > 708 (exp(-y) < 3.3e-308) it
returns 0.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic

from jetsolve.field._arrays import particle_arrays

__all__ = [
    "AVAILABLE",
    "EXP_REL_ERROR",
    "CELL_SUBDIVISION",
    "CELLS_PER_PARTICLE",
    "MIN_CELL_LIMIT",
    "POINT_BLOCK",
    "TILE_SUBDIVISION",
    "MIN_TILE_POINTS",
    "MAX_TILE_POINTS",
    "SMALL_TABLE",
    "SMALL_TABLE_SHARE",
    "GRID_TILE",
    "kernel_threads",
    "PairSums",
    "ParticleBins",
    "bin_particles",
    "evaluate",
    "grid_velocity",
    "plane_groups",
    "exp_neg",
]

#: Always True (numba is a hard dependency); kept while the tracer and bench/flops.py read it.
AVAILABLE = True

#: Bound on the relative error of the hand-written exp(-y) over 0 <= y <= 708.
EXP_REL_ERROR = 1e-15
#: Cells per cutoff radius (cell side = radius_max / CELL_SUBDIVISION).
CELL_SUBDIVISION = 3
#: The cell grid never has more cells than this many per particle (plus a floor).
CELLS_PER_PARTICLE = 8
MIN_CELL_LIMIT = 4096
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
#: SMALL_TABLE_SHARE of the particles' cells or more (most pairs are then within reach anyway).
#: The solve report's 8^3 divergence probe of bench_session.py's 3D scene (200 1-jets, sigma 1/10
#: of the box): 3.6 ms before; 0.69-0.76 ms after (median of 30 calls, five runs, 2026-12-21, no
#: CPU time stolen).
SMALL_TABLE = 512
SMALL_TABLE_SHARE = 0.25
#: Grid points per tile along x, y, z in ``grid_velocity`` (z is the vectorised axis).
GRID_TILE = (4, 16, 32)

# Rows of the particle table (structure of arrays, sorted by cell).
_QX, _PX, _S, _AC, _RC2, _MU = 0, 3, 6, 7, 8, 9
_ROWS_P = 9
_ROWS_MU = 18

_KIND_P_V, _KIND_P_VG, _KIND_MU_V, _KIND_MU_VG = 0, 1, 2, 3

# exp constants: fdlibm's split of ln 2 (ln2_hi has 11 trailing zero bits).
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_Y_MAX = 708.0
_C2 = 1.0 / 2.0
_C3 = 1.0 / 6.0
_C4 = 1.0 / 24.0
_C5 = 1.0 / 120.0
_C6 = 1.0 / 720.0
_C7 = 1.0 / 5040.0
_C8 = 1.0 / 40320.0
_C9 = 1.0 / 362880.0
_C10 = 1.0 / 3628800.0
_C11 = 1.0 / 39916800.0
_C12 = 1.0 / 479001600.0
_C13 = 1.0 / 6227020800.0

# Pair loops may reassociate sums (that is what lets them vectorise) but keep
# NaN/Inf semantics; the exp itself only contracts to FMA (no reassociation,
# which would undo the Cody-Waite reduction).
_LOOP_MATH = {"nsz", "arcp", "contract", "reassoc"}
_EXP_MATH = {"contract"}

_CALL_LOCK = threading.Lock()  # the workqueue threading layer is not re-entrant


@contextlib.contextmanager
def kernel_threads(count: int | None) -> Iterator[None]:
    """Run the calling thread's parallel kernels on at most ``count`` threads (None: all).

    numba's thread count is per calling thread, so other threads are not affected;
    the previous count comes back on exit.
    """
    if count is None:
        yield
        return
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count must be an integer >= 1 or None, got {count!r}")
    previous = numba.get_num_threads()
    numba.set_num_threads(min(count, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


class PairSums(NamedTuple):
    """Velocity (m, d) and, if asked for, gradient (m, d, d) (else None)."""

    velocity: np.ndarray
    gradient: np.ndarray | None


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
        (``kernels.kernel_coefficients``).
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
    groups = list(groups)
    if not groups:
        raise ValueError("groups must hold at least one ParticleBins")
    d = groups[0].dim
    if any(g.dim != d for g in groups):
        raise ValueError(f"groups must share one dimension, got {[g.dim for g in groups]}")
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != d:
        raise ValueError(f"points must have shape (m, {d}), got {x.shape}")
    m = x.shape[0]
    x3 = np.zeros((m, 3))
    x3[:, :d] = x
    width = 12 if with_gradient else 3
    out = np.zeros((m, width))
    if m:
        with _CALL_LOCK:
            previous = numba.set_parallel_chunksize(1)
            try:
                for g in groups:
                    if g.n == 0:
                        continue
                    kind = (
                        (_KIND_MU_VG if with_gradient else _KIND_MU_V)
                        if g.has_mu
                        else (_KIND_P_VG if with_gradient else _KIND_P_V)
                    )
                    _pair_sums(x3, g.table, g.start, g.origin, g.cell, g.shape, g.reach, kind, out)
            finally:
                numba.set_parallel_chunksize(previous)
    velocity = np.ascontiguousarray(out[:, :d])
    gradient = (
        np.ascontiguousarray(out[:, 3:].reshape(m, 3, 3)[:, :d, :d]) if with_gradient else None
    )
    return PairSums(velocity, gradient)


def grid_velocity(groups, axes, plane=None) -> np.ndarray:
    """Velocity on the tensor grid of sample coordinates ``axes``, shape (*len(axes), d).

    The same sums as :func:`evaluate` at the points of ``np.meshgrid(*axes,
    indexing="ij")``, but exp(-s |x|^2) = exp(-s dx^2) exp(-s dy^2) exp(-s dz^2) is
    formed from per-axis factors computed once per (tile, particle), so a pair
    costs a few multiply-adds instead of an exponential.  A 2D grid is summed as
    the plane y = 0 of a 3D one, its y axis on z (the tiles vectorise along z).

    Parameters
    ----------
    groups : sequence of ParticleBins
        All of dimension d = len(axes).
    axes : sequence of d array_like, each 1-D and finite
    plane : sequence of ParticleBins, optional
        2D only: ``plane_groups(groups)``, for a caller that sums several grids of one
        field (sampling slabs) and keeps them, so the particles are binned once.

    Returns
    -------
    ndarray, shape (len(axes[0]), ..., d), 'ij' indexing
    """
    groups = list(groups)
    if not groups:
        raise ValueError("groups must hold at least one ParticleBins")
    d = groups[0].dim
    if any(g.dim != d for g in groups):
        raise ValueError(f"groups must share one dimension, got {[g.dim for g in groups]}")
    if len(axes) != d:
        raise ValueError(f"axes must hold {d} arrays, got {len(axes)}")
    coords = [np.ascontiguousarray(np.asarray(ax, dtype=float)) for ax in axes]
    for k, ax in enumerate(coords):
        if ax.ndim != 1 or not np.all(np.isfinite(ax)):
            raise ValueError(f"axes[{k}] must be a finite 1-D array, got shape {ax.shape}")
    if d == 2:
        # The plane (x, y) summed as the plane y = 0 of 3D, its y on the kernel's z axis: the
        # vectorised axis then has len(y) points, not 1.  The sums only use dot products,
        # mu x, mu^T x and trace(mu), so swapping two axes changes nothing but the labels.
        groups = list(plane) if plane is not None else plane_groups(groups)
        coords = [coords[0], np.zeros(1), coords[1]]
    res = tuple(ax.size for ax in coords)
    out = np.zeros((3, *res))
    if all(res):
        with _CALL_LOCK:
            previous = numba.set_parallel_chunksize(1)
            try:
                for g in groups:
                    if g.n:
                        _grid_sums(
                            *coords,
                            g.table,
                            g.start,
                            g.origin,
                            g.cell,
                            g.shape,
                            g.reach,
                            g.has_mu,
                            out,
                        )
            finally:
                numba.set_parallel_chunksize(previous)
    if d == 2:
        return np.stack([out[0, :, 0, :], out[2, :, 0, :]], axis=-1)
    return np.ascontiguousarray(np.moveaxis(out, 0, -1))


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


def exp_neg(y) -> np.ndarray:
    """The kernels' exp(-y) for y >= 0, elementwise (for tests and checks)."""
    y = np.asarray(y, dtype=float)
    if np.any(~(y >= 0)):
        raise ValueError("y must be >= 0 (and not NaN)")
    out = np.empty(y.size)
    _exp_neg_array(np.ascontiguousarray(y).ravel(), out)
    return out.reshape(y.shape)



@intrinsic
def _bits_to_float(typingctx, bits):
    """Reinterpret an int64 as the float64 with the same bits."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen

@njit(cache=True)
def small_compact_table(n, reach, cell, shape):
    """True when an isolated point should loop over the whole table (``SMALL_TABLE``):
    at most SMALL_TABLE particles, and a ball of radius reach covers SMALL_TABLE_SHARE of
    their cells or more (a disc when the cells form one plane, as in 2D)."""
    ratio = reach / cell
    ball = np.pi * ratio**2 if shape[2] == 1 else 4.0 / 3.0 * np.pi * ratio**3
    return n <= SMALL_TABLE and ball >= SMALL_TABLE_SHARE * (shape[0] * shape[1] * shape[2])

@njit(cache=True, fastmath=_EXP_MATH)
def _exp_neg(y):
    x = -min(y, _Y_MAX)
    k = np.int64(x * _LOG2E - 0.5)  # x <= 0: truncation of x/ln2 - 1/2 rounds to nearest
    kf = np.float64(k)
    f = (x - kf * _LN2_HI) - kf * _LN2_LO
    e = _C13
    e = e * f + _C12
    e = e * f + _C11
    e = e * f + _C10
    e = e * f + _C9
    e = e * f + _C8
    e = e * f + _C7
    e = e * f + _C6
    e = e * f + _C5
    e = e * f + _C4
    e = e * f + _C3
    e = e * f + _C2
    e = e * f + 1.0
    e = e * f + 1.0
    e = e * _bits_to_float((k + 1023) << 52)
    return e if y <= _Y_MAX else 0.0

@njit(cache=True, parallel=True)
def _exp_neg_array(y, out):
    for i in prange(y.size):
        out[i] = _exp_neg(y[i])

@njit(cache=True, fastmath=_LOOP_MATH)
def _run_p_v(x0, x1, x2, T, lo, hi, out, i):
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    for j in range(np.uint64(lo), np.uint64(hi)):  # unsigned: no wraparound, no gathers
        d0 = x0 - T[0, j]
        d1 = x1 - T[1, j]
        d2 = x2 - T[2, j]
        r2 = d0 * d0 + d1 * d1 + d2 * d2
        ac = T[7, j]
        phi = _exp_neg(T[6, j] * r2)
        phi = phi if r2 <= T[8, j] else 0.0
        p0 = T[3, j]
        p1 = T[4, j]
        p2 = T[5, j]
        e0 = phi * (1.0 - ac * r2)
        g = phi * ac * (d0 * p0 + d1 * p1 + d2 * p2)
        u0 += e0 * p0 + g * d0
        u1 += e0 * p1 + g * d1
        u2 += e0 * p2 + g * d2
    out[i, 0] += u0
    out[i, 1] += u1
    out[i, 2] += u2

@njit(cache=True, fastmath=_LOOP_MATH)
def _run_p_vg(x0, x1, x2, T, lo, hi, out, i):
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    g00 = 0.0
    g01 = 0.0
    g02 = 0.0
    g10 = 0.0
    g11 = 0.0
    g12 = 0.0
    g20 = 0.0
    g21 = 0.0
    g22 = 0.0
    for j in range(np.uint64(lo), np.uint64(hi)):  # unsigned: no wraparound, no gathers
        d0 = x0 - T[0, j]
        d1 = x1 - T[1, j]
        d2 = x2 - T[2, j]
        r2 = d0 * d0 + d1 * d1 + d2 * d2
        s = T[6, j]
        ac = T[7, j]
        phi = _exp_neg(s * r2)
        phi = phi if r2 <= T[8, j] else 0.0
        p0 = T[3, j]
        p1 = T[4, j]
        p2 = T[5, j]
        ts = 2.0 * s
        e0 = 1.0 - ac * r2
        dd = ac * (d0 * p0 + d1 * p1 + d2 * p2)
        b0 = e0 * p0 + dd * d0
        b1 = e0 * p1 + dd * d1
        b2 = e0 * p2 + dd * d2
        u0 += phi * b0
        u1 += phi * b1
        u2 += phi * b2
        # G_il = ac x_i p_l - x_l R_i + delta_il D,  R = 2 ac p + 2 s B
        a0 = phi * ac * d0
        a1 = phi * ac * d1
        a2 = phi * ac * d2
        R0 = phi * (2.0 * ac * p0 + ts * b0)
        R1 = phi * (2.0 * ac * p1 + ts * b1)
        R2 = phi * (2.0 * ac * p2 + ts * b2)
        D = phi * dd
        g00 += a0 * p0 - d0 * R0 + D
        g01 += a0 * p1 - d1 * R0
        g02 += a0 * p2 - d2 * R0
        g10 += a1 * p0 - d0 * R1
        g11 += a1 * p1 - d1 * R1 + D
        g12 += a1 * p2 - d2 * R1
        g20 += a2 * p0 - d0 * R2
        g21 += a2 * p1 - d1 * R2
        g22 += a2 * p2 - d2 * R2 + D
    out[i, 0] += u0
    out[i, 1] += u1
    out[i, 2] += u2
    out[i, 3] += g00
    out[i, 4] += g01
    out[i, 5] += g02
    out[i, 6] += g10
    out[i, 7] += g11
    out[i, 8] += g12
    out[i, 9] += g20
    out[i, 10] += g21
    out[i, 11] += g22

@njit(cache=True, fastmath=_LOOP_MATH)
def _run_mu_v(x0, x1, x2, T, lo, hi, out, i):
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    for j in range(np.uint64(lo), np.uint64(hi)):  # unsigned: no wraparound, no gathers
        d0 = x0 - T[0, j]
        d1 = x1 - T[1, j]
        d2 = x2 - T[2, j]
        r2 = d0 * d0 + d1 * d1 + d2 * d2
        s = T[6, j]
        ac = T[7, j]
        phi = _exp_neg(s * r2)
        phi = phi if r2 <= T[8, j] else 0.0
        m00 = T[9, j]
        m01 = T[10, j]
        m02 = T[11, j]
        m10 = T[12, j]
        m11 = T[13, j]
        m12 = T[14, j]
        m20 = T[15, j]
        m21 = T[16, j]
        m22 = T[17, j]
        w0 = m00 * d0 + m01 * d1 + m02 * d2
        w1 = m10 * d0 + m11 * d1 + m12 * d2
        w2 = m20 * d0 + m21 * d1 + m22 * d2
        v0 = m00 * d0 + m10 * d1 + m20 * d2
        v1 = m01 * d0 + m11 * d1 + m21 * d2
        v2 = m02 * d0 + m12 * d1 + m22 * d2
        ts = 2.0 * s
        q0 = T[3, j] + ts * w0
        q1 = T[4, j] + ts * w1
        q2 = T[5, j] + ts * w2
        # B = e0 (p + 2 s w) + x D - ac (v - 2 w),  D = ac (x.p - t + 2 s x.w)
        e0 = phi * (1.0 - ac * r2)
        dd = phi * ac * (d0 * q0 + d1 * q1 + d2 * q2 - (m00 + m11 + m22))
        c = phi * ac
        u0 += e0 * q0 + dd * d0 - c * (v0 - 2.0 * w0)
        u1 += e0 * q1 + dd * d1 - c * (v1 - 2.0 * w1)
        u2 += e0 * q2 + dd * d2 - c * (v2 - 2.0 * w2)
    out[i, 0] += u0
    out[i, 1] += u1
    out[i, 2] += u2

@njit(cache=True, fastmath=_LOOP_MATH)
def _run_mu_vg(x0, x1, x2, T, lo, hi, out, i):
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    g00 = 0.0
    g01 = 0.0
    g02 = 0.0
    g10 = 0.0
    g11 = 0.0
    g12 = 0.0
    g20 = 0.0
    g21 = 0.0
    g22 = 0.0
    for j in range(np.uint64(lo), np.uint64(hi)):  # unsigned: no wraparound, no gathers
        d0 = x0 - T[0, j]
        d1 = x1 - T[1, j]
        d2 = x2 - T[2, j]
        r2 = d0 * d0 + d1 * d1 + d2 * d2
        s = T[6, j]
        ac = T[7, j]
        phi = _exp_neg(s * r2)
        phi = phi if r2 <= T[8, j] else 0.0
        p0 = T[3, j]
        p1 = T[4, j]
        p2 = T[5, j]
        m00 = T[9, j]
        m01 = T[10, j]
        m02 = T[11, j]
        m10 = T[12, j]
        m11 = T[13, j]
        m12 = T[14, j]
        m20 = T[15, j]
        m21 = T[16, j]
        m22 = T[17, j]
        w0 = m00 * d0 + m01 * d1 + m02 * d2
        w1 = m10 * d0 + m11 * d1 + m12 * d2
        w2 = m20 * d0 + m21 * d1 + m22 * d2
        v0 = m00 * d0 + m10 * d1 + m20 * d2
        v1 = m01 * d0 + m11 * d1 + m21 * d2
        v2 = m02 * d0 + m12 * d1 + m22 * d2
        ts = 2.0 * s
        q0 = p0 + ts * w0
        q1 = p1 + ts * w1
        q2 = p2 + ts * w2
        e0 = 1.0 - ac * r2
        dd = ac * (d0 * q0 + d1 * q1 + d2 * q2 - (m00 + m11 + m22))
        b0 = e0 * q0 + dd * d0 - ac * (v0 - 2.0 * w0)
        b1 = e0 * q1 + dd * d1 - ac * (v1 - 2.0 * w1)
        b2 = e0 * q2 + dd * d2 - ac * (v2 - 2.0 * w2)
        u0 += phi * b0
        u1 += phi * b1
        u2 += phi * b2
        # G_il = ac x_i (p_l + 2 s (w_l + v_l)) - x_l R_i
        #        + (2 ac + 2 s e0) mu_il - ac mu_li + delta_il D,
        # R = 2 ac (p + 2 s w) + 2 s B
        a0 = phi * ac * d0
        a1 = phi * ac * d1
        a2 = phi * ac * d2
        P0 = q0 + ts * v0
        P1 = q1 + ts * v1
        P2 = q2 + ts * v2
        R0 = phi * (2.0 * ac * q0 + ts * b0)
        R1 = phi * (2.0 * ac * q1 + ts * b1)
        R2 = phi * (2.0 * ac * q2 + ts * b2)
        e1 = phi * (2.0 * ac + ts * e0)
        c = phi * ac
        D = phi * dd
        g00 += a0 * P0 - d0 * R0 + e1 * m00 - c * m00 + D
        g01 += a0 * P1 - d1 * R0 + e1 * m01 - c * m10
        g02 += a0 * P2 - d2 * R0 + e1 * m02 - c * m20
        g10 += a1 * P0 - d0 * R1 + e1 * m10 - c * m01
        g11 += a1 * P1 - d1 * R1 + e1 * m11 - c * m11 + D
        g12 += a1 * P2 - d2 * R1 + e1 * m12 - c * m21
        g20 += a2 * P0 - d0 * R2 + e1 * m20 - c * m02
        g21 += a2 * P1 - d1 * R2 + e1 * m21 - c * m12
        g22 += a2 * P2 - d2 * R2 + e1 * m22 - c * m22 + D
    out[i, 0] += u0
    out[i, 1] += u1
    out[i, 2] += u2
    out[i, 3] += g00
    out[i, 4] += g01
    out[i, 5] += g02
    out[i, 6] += g10
    out[i, 7] += g11
    out[i, 8] += g12
    out[i, 9] += g20
    out[i, 10] += g21
    out[i, 11] += g22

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

@njit(cache=True)
def _run(kind, x0, x1, x2, T, lo, hi, out, i):
    if kind == _KIND_P_V:
        _run_p_v(x0, x1, x2, T, lo, hi, out, i)
    elif kind == _KIND_P_VG:
        _run_p_vg(x0, x1, x2, T, lo, hi, out, i)
    elif kind == _KIND_MU_V:
        _run_mu_v(x0, x1, x2, T, lo, hi, out, i)
    else:
        _run_mu_vg(x0, x1, x2, T, lo, hi, out, i)

_grow_to_limit_jit = njit(cache=True)(_grow_to_limit)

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
def _pair_sums(points, T, start, origin, cell, shape, reach, kind, out):
    m = points.shape[0]
    finite = np.empty(m, dtype=np.bool_)
    for i in range(m):
        finite[i] = (
            np.isfinite(points[i, 0])
            and np.isfinite(points[i, 1])
            and np.isfinite(points[i, 2])
        )
        if not finite[i]:
            for c in range(out.shape[1]):
                out[i, c] = np.nan
    if not np.isfinite(reach):  # no truncation: every point meets every particle
        blocks = (m + POINT_BLOCK - 1) // POINT_BLOCK
        for blk in prange(blocks):
            for i in range(blk * POINT_BLOCK, min(m, (blk + 1) * POINT_BLOCK)):
                if finite[i]:
                    _run(
                        kind, points[i, 0], points[i, 1], points[i, 2], T, 0, T.shape[1], out, i
                    )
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
                    _run(
                        kind, points[i, 0], points[i, 1], points[i, 2], T, 0, T.shape[1], out, i
                    )
                    continue
                for ax in range(3):
                    box[ax, 0] = points[i, ax]
                    box[ax, 1] = points[i, ax]
                lo, hi, count = _ranges(box, reach, start, origin, cell, shape)
                for r in range(count):
                    _run(
                        kind, points[i, 0], points[i, 1], points[i, 2], T, lo[r], hi[r], out, i
                    )

@njit(cache=True, fastmath=_LOOP_MATH)
def _grid_p(T, j, acc, dxs, dys, dzs, ex, ey, ez, lx, ly, lz):
    ac = T[7, j]
    rc2 = T[8, j]
    p0 = T[3, j]
    p1 = T[4, j]
    p2 = T[5, j]
    for a in range(lx):
        for b in range(ly):
            dx = dxs[a]
            dy = dys[b]
            dxy2 = dx * dx + dy * dy
            if dxy2 > rc2:
                continue
            exy = ex[a] * ey[b]
            xp_xy = dx * p0 + dy * p1
            for c in range(lz):
                dz = dzs[c]
                r2 = dxy2 + dz * dz
                phi = exy * ez[c] if r2 <= rc2 else 0.0
                e0 = phi * (1.0 - ac * r2)
                g = phi * ac * (xp_xy + dz * p2)
                acc[0, a, b, c] += e0 * p0 + g * dx
                acc[1, a, b, c] += e0 * p1 + g * dy
                acc[2, a, b, c] += e0 * p2 + g * dz

@njit(cache=True, fastmath=_LOOP_MATH)
def _grid_mu(T, j, acc, dxs, dys, dzs, ex, ey, ez, lx, ly, lz):
    # The terms of _run_mu_v split into a row part (dx, dy) and a dz part:
    # w = wxy + mu[:, 2] dz, v = vxy + mu[2, :] dz, q = p + 2 s w, h = v - 2 w.
    s = T[6, j]
    ac = T[7, j]
    rc2 = T[8, j]
    p0 = T[3, j]
    p1 = T[4, j]
    p2 = T[5, j]
    m00 = T[9, j]
    m01 = T[10, j]
    m02 = T[11, j]
    m10 = T[12, j]
    m11 = T[13, j]
    m12 = T[14, j]
    m20 = T[15, j]
    m21 = T[16, j]
    m22 = T[17, j]
    ts = 2.0 * s
    trace = m00 + m11 + m22
    tq0 = ts * m02
    tq1 = ts * m12
    tq2 = ts * m22
    hz0 = m20 - 2.0 * m02
    hz1 = m21 - 2.0 * m12
    hz2 = m22 - 2.0 * m22
    for a in range(lx):
        for b in range(ly):
            dx = dxs[a]
            dy = dys[b]
            dxy2 = dx * dx + dy * dy
            if dxy2 > rc2:
                continue
            exy = ex[a] * ey[b]
            w0 = m00 * dx + m01 * dy
            w1 = m10 * dx + m11 * dy
            w2 = m20 * dx + m21 * dy
            qx0 = p0 + ts * w0
            qx1 = p1 + ts * w1
            qx2 = p2 + ts * w2
            hx0 = m00 * dx + m10 * dy - 2.0 * w0
            hx1 = m01 * dx + m11 * dy - 2.0 * w1
            hx2 = m02 * dx + m12 * dy - 2.0 * w2
            A0 = dx * qx0 + dy * qx1 - trace
            A1 = dx * tq0 + dy * tq1
            for c in range(lz):
                dz = dzs[c]
                r2 = dxy2 + dz * dz
                phi = exy * ez[c] if r2 <= rc2 else 0.0
                q0 = qx0 + tq0 * dz
                q1 = qx1 + tq1 * dz
                q2 = qx2 + tq2 * dz
                cc = phi * ac
                e0 = phi - cc * r2
                dd = cc * (A0 + dz * (A1 + q2))
                acc[0, a, b, c] += e0 * q0 + dd * dx - cc * (hx0 + hz0 * dz)
                acc[1, a, b, c] += e0 * q1 + dd * dy - cc * (hx1 + hz1 * dz)
                acc[2, a, b, c] += e0 * q2 + dd * dz - cc * (hx2 + hz2 * dz)

@njit(cache=True, fastmath=_LOOP_MATH)
def _axis_factors(axis, start, count, q, s, d_out, e_out):
    for a in range(count):
        d_out[a] = axis[start + a] - q
    for a in range(count):
        e_out[a] = _exp_neg(s * d_out[a] * d_out[a])

@njit(cache=True, parallel=True)
def _grid_sums(xs, ys, zs, T, start, origin, cell, shape, reach, has_mu, out):
    nx = xs.size
    ny = ys.size
    nz = zs.size
    tx = min(nx, GRID_TILE[0])
    ty = min(ny, GRID_TILE[1])
    tz = min(nz, GRID_TILE[2])
    ntx = (nx + tx - 1) // tx
    nty = (ny + ty - 1) // ty
    ntz = (nz + tz - 1) // tz
    for tile in prange(ntx * nty * ntz):
        x0 = (tile % ntx) * tx
        y0 = ((tile // ntx) % nty) * ty
        z0 = (tile // (ntx * nty)) * tz
        lx = min(nx, x0 + tx) - x0
        ly = min(ny, y0 + ty) - y0
        lz = min(nz, z0 + tz) - z0
        box = np.empty((3, 2))
        box[0, 0] = xs[x0 : x0 + lx].min()
        box[0, 1] = xs[x0 : x0 + lx].max()
        box[1, 0] = ys[y0 : y0 + ly].min()
        box[1, 1] = ys[y0 : y0 + ly].max()
        box[2, 0] = zs[z0 : z0 + lz].min()
        box[2, 1] = zs[z0 : z0 + lz].max()
        if np.isfinite(reach):
            lo, hi, count = _ranges(box, reach, start, origin, cell, shape)
            buf, n_buf = _gather(T, box, lo, hi, count)
        else:
            buf = T
            n_buf = T.shape[1]
        acc = np.zeros((3, lx, ly, lz))
        dxs = np.empty(lx)
        dys = np.empty(ly)
        dzs = np.empty(lz)
        ex = np.empty(lx)
        ey = np.empty(ly)
        ez = np.empty(lz)
        for j in range(n_buf):
            s = buf[6, j]
            _axis_factors(xs, x0, lx, buf[0, j], s, dxs, ex)
            _axis_factors(ys, y0, ly, buf[1, j], s, dys, ey)
            _axis_factors(zs, z0, lz, buf[2, j], s, dzs, ez)
            if has_mu:
                _grid_mu(buf, j, acc, dxs, dys, dzs, ex, ey, ez, lx, ly, lz)
            else:
                _grid_p(buf, j, acc, dxs, dys, dzs, ex, ey, ez, lx, ly, lz)
        for k in range(3):
            for a in range(lx):
                for b in range(ly):
                    for c in range(lz):
                        out[k, x0 + a, y0 + b, z0 + c] += acc[k, a, b, c]
