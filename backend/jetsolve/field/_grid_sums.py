"""Compiled velocity sums on a tensor grid of sample coordinates, parallel over grid tiles.

The sums of ``_point_sums`` at the points of ``np.meshgrid(*axes, indexing="ij")``, with
the Gaussian factored: exp(-s |x|^2) = exp(-s dx^2) exp(-s dy^2) exp(-s dz^2) from per-axis
factors computed once per (tile, particle), so a pair costs a few multiply-adds instead of
an exponential.  Each tile of ``GRID_TILE`` points gathers its candidate particles once
(``_cells``), the cutoff applied per pair.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from jetsolve.field._cells import _gather, _ranges, group_dim, plane_groups
from jetsolve.field._exp import _LOOP_MATH, _exp_neg
from jetsolve.field._threads import one_caller

__all__ = ["grid_velocity"]

#: Grid points per tile along x, y, z in ``grid_velocity`` (z is the vectorised axis).
GRID_TILE = (4, 16, 32)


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
    groups, d = group_dim(groups)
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
        with one_caller():
            for g in groups:
                if g.n:
                    _grid_sums(
                        *coords, g.table, g.start, g.origin, g.cell, g.shape, g.reach, g.has_mu, out
                    )
    if d == 2:
        return np.stack([out[0, :, 0, :], out[2, :, 0, :]], axis=-1)
    return np.ascontiguousarray(np.moveaxis(out, 0, -1))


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
