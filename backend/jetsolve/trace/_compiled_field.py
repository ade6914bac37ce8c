"""Velocity fields the compiled tracer evaluates inside numba: exact cell-list sums, or a grid.

Notes
-----
Two ways to give the compiled tracer a velocity without calling back into Python:

- **exact**: the particles of a :class:`~jetsolve.field.jet_field.JetField`, binned as for
  ``field._pair_sums`` (same truncation rule, same pair kernels ``_run_p_v`` /
  ``_run_mu_v``); a point walks the cell rows within reach of it.  The same
  numbers as ``JetField(backend="numba").velocity`` up to summation order.
- **grid**: velocities sampled on a node grid covering the box plus
  ``GRID_MARGIN`` cells on every side (``_pair_sums.grid_velocity``'s tensor-grid
  kernel for a JetField in 3D, the cell list in 2D, or any Python velocity
  callable) and interpolated with cubic B-splines (:func:`bspline_prefilter`, the
  recursive filter of ``scipy.ndimage.spline_filter``, turns the samples into
  B-spline coefficients, mirror boundary; bicubic in 2D,
  tricubic in 3D): C2, error O(cell^4) away from the grid's edge (the mirror
  boundary's error decays by 0.27 per cell inwards, hence the margin).  The error
  falls about fourfold from a cell of sigma / 3 to sigma / 4, and Catmull-Rom cubics
  are several times less accurate at the same cell.  The defaults,
  ``GRID_CELLS_PER_SIGMA``, are sigma / 6 in 2D (a 2D grid is cheap) and sigma / 3 in 3D
  (the grid build is most of its cost): max |u_grid - u| / max |u| stays under 1e-3 (2D)
  and 6e-3 (3D) (``tests/jetsolve/trace/test_compiled.py``).  A JetField is sampled with
  truncation ``GRID_TOL`` (1e-4, cutoff 4.2 sigma instead of 5.5 for 1e-9): far fewer
  pairs, and an error far below the interpolation's.  Points outside the sampled box
  extrapolate the nearest cubic patch.

The kernels take the field as six arrays (:attr:`FastField.data`: grid values,
a geometry array ``G``, and two particle tables with their cell starts) whose
layout is the same in both modes (the unused part holds empty arrays), so one
compiled tracer serves both.  (Arrays, not a tuple of them: numba passes a
tuple by value at every call, which costs more than the interpolation itself.)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from jetsolve.field._pair_sums import _CALL_LOCK, _box_gap, _cell_span, _run_mu_v, _run_p_v
from jetsolve.field.jet_field import JetField

MODE_EXACT = 0
MODE_GRID = 1
MODES = {"exact": MODE_EXACT, "grid": MODE_GRID}

#: Grid cells per smallest sigma of the field, by dimension (grid mode: cell = sigma_min / this).
GRID_CELLS_PER_SIGMA = {2: 6.0, 3: 3.0}
#: Truncation tolerance of the sampled field (grid mode): far below the interpolation error.
GRID_TOL = 1e-4
#: Sampled cells beyond the box on every side (the spline's boundary error decays over them).
GRID_MARGIN = 3
#: A particle group this small is summed in one loop (cutoff per pair) instead of walking cell rows.
DENSE_GROUP = 512
#: Largest grid (nodes); a finer one is refused (``FastField.for_field`` falls back to exact).
MAX_GRID_NODES = 1 << 21
#: Largest grid ``FastField.for_field`` builds, by dimension (3D: 64^3): beyond it the build would
#: cost more than tracing a preview's lines on the exact field.
AUTO_GRID_NODES = {2: 1 << 20, 3: 1 << 18}

__all__ = ["GRID_CELLS_PER_SIGMA", "FastField", "velocity_at"]


# Layout of the geometry array G (float64) of FastField.data = (V, G, T0, S0, T1, S1).
G_MODE, G_DIM = 0, 1
G_ORIGIN, G_INV, G_N = 2, 5, 8  # grid: 3 entries each
G_GROUP = 11  # group k at G_GROUP + G_GROUP_SIZE k: origin (3), cell, shape (3), reach, has_mu
G_GROUP_SIZE = 9
G_SIZE = G_GROUP + 2 * G_GROUP_SIZE


def _geometry(mode: int, dim: int) -> np.ndarray:
    G = np.zeros(G_SIZE)
    G[G_MODE] = mode
    G[G_DIM] = dim
    G[G_INV : G_INV + 3] = 1.0
    G[G_N : G_N + 3] = 1.0
    for k in range(2):
        base = G_GROUP + G_GROUP_SIZE * k
        G[base + 3] = 1.0
        G[base + 4 : base + 7] = 1.0
        G[base + 7] = 1.0
    return G


def _empty_group():
    return np.zeros((9, 0)), np.zeros(2, dtype=np.int64)


def _put_group(G, k, g) -> tuple:
    base = G_GROUP + G_GROUP_SIZE * k
    G[base : base + 3] = g.origin
    G[base + 3] = g.cell
    G[base + 4 : base + 7] = g.shape
    G[base + 7] = g.reach
    G[base + 8] = 1.0 if g.has_mu else 0.0
    return np.ascontiguousarray(g.table), np.ascontiguousarray(g.start, dtype=np.int64)


def grid_axes(bounds_min, bounds_max, cell: float) -> list[np.ndarray]:
    """Node coordinates per axis: the box plus GRID_MARGIN cells each side, spacing <= cell."""
    lo = np.asarray(bounds_min, dtype=float)
    hi = np.asarray(bounds_max, dtype=float)
    axes = []
    for k in range(lo.shape[0]):
        cells = max(1, int(math.ceil((hi[k] - lo[k]) / cell - 1e-9)))
        h = (hi[k] - lo[k]) / cells
        axes.append(lo[k] + h * np.arange(-GRID_MARGIN, cells + GRID_MARGIN + 1))
    return axes


@dataclass(frozen=True, eq=False)
class FastField:
    """A velocity field in the form the compiled tracer evaluates.

    Build one with :meth:`exact`, :meth:`grid` or :meth:`sampled`.  Calling it
    (``field(points)``) evaluates it through the same compiled code the tracer
    uses, so the reference tracer can run on exactly the same field.

    Attributes
    ----------
    dim : int
    mode : {"exact", "grid"}
    data : tuple
        What the kernels take (see the module notes).
    cell : float or None
        Grid spacing (largest over the axes); None in exact mode.
    """

    dim: int
    mode: str
    data: tuple
    cell: float | None = None

    @classmethod
    def exact(cls, field) -> FastField:
        """The exact (truncated at ``field.tol``) sums of a JetField's particles."""
        G = _geometry(MODE_EXACT, field.dim)
        binned = list(field._fast_groups) if field.n else []
        if len(binned) > 2:
            raise ValueError(f"a field has at most 2 particle groups, got {len(binned)}")
        groups = [_put_group(G, k, g) for k, g in enumerate(binned)]
        while len(groups) < 2:
            groups.append(_empty_group())
        data = (np.zeros(3), G) + groups[0] + groups[1]
        return cls(field.dim, "exact", data)

    @classmethod
    def grid(cls, field, bounds_min, bounds_max, cell: float | None = None) -> FastField:
        """A JetField sampled on a grid of spacing ``cell`` (sigma_min / GRID_CELLS_PER_SIGMA)."""
        if cell is None:
            cell = float(np.min(field.sigma)) / GRID_CELLS_PER_SIGMA[field.dim] if field.n else 1.0
        axes = _checked_axes(bounds_min, bounds_max, cell, field.dim)
        if field.n:
            coarse = JetField(
                field.positions,
                field.momenta,
                field.mu,
                field.sigma,
                a=field.a,
                tol=max(field.tol, GRID_TOL) if field.tol > 0 else GRID_TOL,
                backend="numba",
            )
            values = np.asarray(coarse.velocity_on_grid(axes), dtype=float)
        else:
            values = np.zeros(tuple(a.size for a in axes) + (field.dim,))
        return cls._from_values(axes, values)

    @classmethod
    def sampled(
        cls, velocity: Callable[[np.ndarray], np.ndarray], bounds_min, bounds_max, cell: float
    ) -> FastField:
        """Any velocity callable ``(m, d) -> (m, d)`` sampled on a grid of spacing ``cell``."""
        d = np.asarray(bounds_min).shape[0]
        axes = _checked_axes(bounds_min, bounds_max, cell, d)
        mesh = np.meshgrid(*axes, indexing="ij")
        pts = np.stack([m.ravel() for m in mesh], axis=1)
        values = np.asarray(velocity(pts), dtype=float).reshape(tuple(a.size for a in axes) + (d,))
        return cls._from_values(axes, values)

    @classmethod
    def _from_values(cls, axes, values) -> FastField:
        d = len(axes)
        v = np.zeros(tuple(a.size for a in axes) + (1,) * (3 - d) + (3,))
        v[..., :d] = np.asarray(values, dtype=float).reshape(v.shape[:3] + (d,))
        with _CALL_LOCK:  # numba's parallel pool serves one caller at a time
            bspline_prefilter(v)
        G = _geometry(MODE_GRID, d)
        for k, ax in enumerate(axes):
            G[G_ORIGIN + k] = ax[0]
            G[G_INV + k] = 1.0 / (ax[1] - ax[0])
            G[G_N + k] = ax.size
        data = (np.ascontiguousarray(v).ravel(), G) + _empty_group() + _empty_group()
        cell = float(max(ax[1] - ax[0] for ax in axes))
        return cls(d, "grid", data, cell)

    @classmethod
    def for_field(cls, field, mode: str, bounds_min=None, bounds_max=None) -> FastField:
        """``mode`` "exact", or "grid" over the box (exact past AUTO_GRID_NODES grid nodes)."""
        if mode not in MODES:
            raise ValueError(f"field mode must be one of {tuple(MODES)}, got {mode!r}")
        if mode == "grid" and field.n:
            cell = float(np.min(field.sigma)) / GRID_CELLS_PER_SIGMA[field.dim]
            extent = np.asarray(bounds_max, dtype=float) - np.asarray(bounds_min, dtype=float)
            nodes = np.prod(np.ceil(extent / cell) + 2 * GRID_MARGIN + 1)
            if nodes <= AUTO_GRID_NODES[field.dim]:
                return cls.grid(field, bounds_min, bounds_max, cell)
        return cls.exact(field)

    def __call__(self, points) -> np.ndarray:
        """Velocity at points (m, d), shape (m, d), through the compiled evaluation."""
        x = np.asarray(points, dtype=float)
        if x.ndim != 2 or x.shape[1] != self.dim:
            raise ValueError(f"points must have shape (m, {self.dim}), got {x.shape}")
        x3 = np.zeros((x.shape[0], 3))
        x3[:, : self.dim] = x
        out = np.empty((x.shape[0], 3))
        _velocity_many(*self.data, x3, out)
        return out[:, : self.dim].copy()


def _checked_axes(bounds_min, bounds_max, cell, dim):
    lo = np.asarray(bounds_min, dtype=float)
    hi = np.asarray(bounds_max, dtype=float)
    finite = np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))
    if lo.shape != (dim,) or hi.shape != (dim,) or not (finite and np.all(lo < hi)):
        raise ValueError(
            f"bounds must be finite with min < max and {dim} entries, "
            f"got {lo.tolist()} and {hi.tolist()}"
        )
    if not (isinstance(cell, (int, float)) and math.isfinite(cell) and cell > 0):
        raise ValueError(f"cell must be a finite number > 0, got {cell!r}")
    axes = grid_axes(lo, hi, float(cell))
    nodes = int(np.prod([a.size for a in axes]))
    if nodes > MAX_GRID_NODES:
        raise ValueError(
            f"a grid of cell {cell:g} has {nodes} nodes, the limit is {MAX_GRID_NODES}"
        )
    return axes


@njit(cache=True, nogil=True)
def _prefilter_block(B, z):
    """Cubic B-spline coefficients along axis 0 of B (n, L), in place, for each of the L columns.

    ``scipy.ndimage.spline_filter1d(order=3, mode="mirror")`` step for step (gain,
    causal pass with the mirror-boundary start, anticausal pass), so it gives the same
    numbers up to rounding; L columns at once keep the recursion's memory access contiguous.
    """
    n, L = B.shape
    gain = (1.0 - z) * (1.0 - 1.0 / z)
    for i in range(n):
        for col in range(L):
            B[i, col] *= gain
    z_n_1 = z ** (n - 1)
    for col in range(L):
        c0 = B[0, col] + z_n_1 * B[n - 1, col]
        z_i = z
        for i in range(1, n - 1):
            c0 += z_i * (B[i, col] + z_n_1 * B[n - 1 - i, col])
            z_i *= z
        B[0, col] = c0 / (1.0 - z_n_1 * z_n_1)
    for i in range(1, n):
        for col in range(L):
            B[i, col] += z * B[i - 1, col]
    tail = z / (z * z - 1.0)
    for col in range(L):
        B[n - 1, col] = (z * B[n - 2, col] + B[n - 1, col]) * tail
    for i in range(n - 2, -1, -1):
        for col in range(L):
            B[i, col] = z * (B[i + 1, col] - B[i, col])


@njit(cache=True, nogil=True, parallel=True)
def bspline_prefilter(v):
    """Samples (n0, n1, n2, w) to cubic B-spline coefficients along every axis longer than 1.

    In place.

    The same as ``scipy.ndimage.spline_filter(order=3, mode="mirror")`` of each of the w
    components (to rounding), at a fraction of its cost: scipy copies and filters one
    strided line at a time.
    """
    n0, n1, n2, w = v.shape
    z = np.sqrt(3.0) - 2.0
    if n2 > 1:
        for i in prange(n0):
            for j in range(n1):
                _prefilter_block(v[i, j], z)
    if n1 > 1:
        for i in prange(n0):
            _prefilter_block(v[i].reshape(n1, n2 * w), z)
    if n0 > 1:
        for j in prange(n1):
            B = np.empty((n0, n2 * w))
            for i in range(n0):
                B[i] = v[i, j].reshape(n2 * w)
            _prefilter_block(B, z)
            for i in range(n0):
                v[i, j] = B[i].reshape(n2, w)


@njit(cache=True, nogil=True)
def _group_sum(T, start, G, base, x0, x1, x2, acc):
    """Add the velocity of one particle group at (x0, x1, x2) into acc[0, :3]."""
    n = T.shape[1]
    if n == 0:
        return
    has_mu = G[base + 8] > 0
    reach = G[base + 7]
    if not np.isfinite(reach):
        if has_mu:
            _run_mu_v(x0, x1, x2, T, 0, n, acc, 0)
        else:
            _run_p_v(x0, x1, x2, T, 0, n, acc, 0)
        return
    if n <= DENSE_GROUP:  # fewer particles than cell rows to walk: one loop, the cutoff per pair
        if has_mu:
            _run_mu_v(x0, x1, x2, T, 0, n, acc, 0)
        else:
            _run_p_v(x0, x1, x2, T, 0, n, acc, 0)
        return
    o0 = G[base]
    o1 = G[base + 1]
    o2 = G[base + 2]
    cell = G[base + 3]
    nx = np.int64(G[base + 4])
    ny = np.int64(G[base + 5])
    nz = np.int64(G[base + 6])
    reach2 = reach * reach
    z_lo, z_hi = _cell_span(x2 - reach, x2 + reach, o2, cell, nz)
    y_lo, y_hi = _cell_span(x1 - reach, x1 + reach, o1, cell, ny)
    for cz in range(z_lo, z_hi + 1):
        gz = _box_gap(x2, x2, o2, cell, cz)
        rem_z = reach2 - gz * gz
        if rem_z < 0.0:
            continue
        for cy in range(y_lo, y_hi + 1):
            gy = _box_gap(x1, x1, o1, cell, cy)
            rem = rem_z - gy * gy
            if rem < 0.0:
                continue
            half = np.sqrt(rem)
            x_lo, x_hi = _cell_span(x0 - half, x0 + half, o0, cell, nx)
            if x_lo > x_hi:
                continue
            row = (cz * ny + cy) * nx
            a = start[row + x_lo]
            b = start[row + x_hi + 1]
            if b > a:
                if has_mu:
                    _run_mu_v(x0, x1, x2, T, a, b, acc, 0)
                else:
                    _run_p_v(x0, x1, x2, T, a, b, acc, 0)


@njit(cache=True, nogil=True)
def _stencil(x, origin, inv, n):
    """Node 0 of the 4-node stencil (clamped so nodes -1 .. 2 exist) and the B-spline weights."""
    f = (x - origin) * inv
    i = np.int64(np.floor(f))
    i = min(max(i, np.int64(1)), np.int64(n) - 3)
    t = f - i
    s = 1.0 - t
    t2 = t * t
    t3 = t2 * t
    return (
        i,
        s * s * s * (1.0 / 6.0),
        (3.0 * t3 - 6.0 * t2 + 4.0) * (1.0 / 6.0),
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * (1.0 / 6.0),
        t3 * (1.0 / 6.0),
    )


# The stencil sums are written out (no loops choosing weights by index): an evaluation is
# then a third cheaper.
@njit(cache=True, nogil=True, inline="always")
def _line4(V, p, c0, c1, c2, c3):
    """sum_c w_c V[p + 3c + (0, 1, 2)]: four consecutive nodes' vectors weighted."""
    return (
        c0 * V[p] + c1 * V[p + 3] + c2 * V[p + 6] + c3 * V[p + 9],
        c0 * V[p + 1] + c1 * V[p + 4] + c2 * V[p + 7] + c3 * V[p + 10],
        c0 * V[p + 2] + c1 * V[p + 5] + c2 * V[p + 8] + c3 * V[p + 11],
    )


@njit(cache=True, nogil=True, inline="always")
def _plane4(V, p, step, b0, b1, b2, b3, c0, c1, c2, c3):
    """Four lines ``step`` apart, weighted by b, each by c (a 4 x 4 patch of nodes)."""
    x0, y0, z0 = _line4(V, p, c0, c1, c2, c3)
    x1, y1, z1 = _line4(V, p + step, c0, c1, c2, c3)
    x2, y2, z2 = _line4(V, p + 2 * step, c0, c1, c2, c3)
    x3, y3, z3 = _line4(V, p + 3 * step, c0, c1, c2, c3)
    return (
        b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3,
        b0 * y0 + b1 * y1 + b2 * y2 + b3 * y3,
        b0 * z0 + b1 * z1 + b2 * z2 + b3 * z3,
    )


@njit(cache=True, nogil=True)
def _grid_velocity(V, G, x0, x1, x2, out, r):
    i, a0, a1, a2, a3 = _stencil(x0, G[G_ORIGIN], G[G_INV], G[G_N])
    j, b0, b1, b2, b3 = _stencil(x1, G[G_ORIGIN + 1], G[G_INV + 1], G[G_N + 1])
    ny = np.int64(G[G_N + 1])
    nz = np.int64(G[G_N + 2])
    if G[G_DIM] == 2:
        # node (i, j) at 3 (i ny + j): a row of 4 in j is a line, 4 rows in i a patch
        u0, u1, _ = _plane4(V, 3 * ((i - 1) * ny + (j - 1)), 3 * ny, a0, a1, a2, a3, b0, b1, b2, b3)
        u2 = 0.0
    else:
        k, c0, c1, c2, c3 = _stencil(x2, G[G_ORIGIN + 2], G[G_INV + 2], G[G_N + 2])
        sj = 3 * nz
        si = sj * ny
        p = 3 * (((i - 1) * ny + (j - 1)) * nz + (k - 1))
        x0_, y0_, z0_ = _plane4(V, p, sj, b0, b1, b2, b3, c0, c1, c2, c3)
        x1_, y1_, z1_ = _plane4(V, p + si, sj, b0, b1, b2, b3, c0, c1, c2, c3)
        x2_, y2_, z2_ = _plane4(V, p + 2 * si, sj, b0, b1, b2, b3, c0, c1, c2, c3)
        x3_, y3_, z3_ = _plane4(V, p + 3 * si, sj, b0, b1, b2, b3, c0, c1, c2, c3)
        u0 = a0 * x0_ + a1 * x1_ + a2 * x2_ + a3 * x3_
        u1 = a0 * y0_ + a1 * y1_ + a2 * y2_ + a3 * y3_
        u2 = a0 * z0_ + a1 * z1_ + a2 * z2_ + a3 * z3_
    out[r, 0] = u0
    out[r, 1] = u1
    out[r, 2] = u2


@njit(cache=True, nogil=True)
def velocity_at(V, G, T0, S0, T1, S1, x0, x1, x2, out, r, acc):
    """u at (x0, x1, x2) into out[r, :3] (z is 0 in 2D); acc is (1, 3) scratch. NaN if not finite.

    Rows of 2-D arrays rather than 1-D views: a view costs reference counting at every call.
    """
    if not (np.isfinite(x0) and np.isfinite(x1) and np.isfinite(x2)):
        out[r, 0] = np.nan
        out[r, 1] = np.nan
        out[r, 2] = np.nan
        return
    if G[G_MODE] == MODE_GRID:
        _grid_velocity(V, G, x0, x1, x2, out, r)
        return
    acc[0, 0] = 0.0
    acc[0, 1] = 0.0
    acc[0, 2] = 0.0
    _group_sum(T0, S0, G, G_GROUP, x0, x1, x2, acc)
    _group_sum(T1, S1, G, G_GROUP + G_GROUP_SIZE, x0, x1, x2, acc)
    out[r, 0] = acc[0, 0]
    out[r, 1] = acc[0, 1]
    out[r, 2] = 0.0 if G[G_DIM] == 2 else acc[0, 2]


@njit(cache=True, nogil=True)
def _velocity_many(V, G, T0, S0, T1, S1, x, out):
    acc = np.zeros((1, 3))
    for i in range(x.shape[0]):
        velocity_at(V, G, T0, S0, T1, S1, x[i, 0], x[i, 1], x[i, 2], out, i, acc)
