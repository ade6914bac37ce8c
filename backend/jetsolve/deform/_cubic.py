"""Compiled cubic B-spline interpolation for deformations: paths with their Jacobian, sampling.

Beside the reference of :mod:`jetsolve.deform.flow` (RK4 through the exact field) and
``scipy.ndimage.map_coordinates`` (order 3). Written here rather than called from scipy because
a deformation needs, per point and RK4 stage, the velocity *and* its gradient from one 4^d
stencil of B-spline coefficients, and the map's d + d^2 channels from one stencil: scipy
evaluates one channel per call with no derivative, single-threaded. The coefficients are the
samples after ``bspline_prefilter`` (mirror boundary, as ``scipy.ndimage.spline_filter``).

Grids are node grids: node i of axis k at ``origin[k] + i h_k``; ``geo`` holds the origin,
1 / h, and the lowest and highest index a path may reach, per axis. A stencil is clamped so that
its four nodes exist; a path point whose index leaves that range on an axis is marked escaped
(and is not moved further).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit, prange

from jetsolve.field._threads import one_caller
from jetsolve.trace._compiled_field import bspline_prefilter

__all__ = ["bspline_coefficients", "rk4_step", "sample"]

#: Points handled per work item (their scratch arrays are allocated once per item).
BLOCK = 256


#: Nodes of the padding continued by the cubic through the last four samples.
CUBIC_PAD = 4


@functools.cache
def _lagrange_beyond(j: int) -> np.ndarray:
    """Weights of samples at 0, 1, 2, 3 giving their cubic's value at 3 + j."""
    x, nodes = 3.0 + j, range(4)
    return np.array([math.prod((x - b) / (a - b) for b in nodes if b != a) for a in nodes])


def _extend(v: np.ndarray, axis: int, count: int) -> np.ndarray:
    """``v`` continued ``count`` nodes past both ends of ``axis`` by each end's cubic."""
    v = np.moveaxis(v, axis, 0)
    head, tail = v[3::-1], v[-4:]
    before = [np.tensordot(_lagrange_beyond(j), head, axes=1) for j in range(count, 0, -1)]
    after = [np.tensordot(_lagrange_beyond(j), tail, axes=1) for j in range(1, count + 1)]
    return np.moveaxis(np.concatenate([np.stack(before), v, np.stack(after)]), 0, axis)


def bspline_coefficients(values: np.ndarray, pad: int = 0) -> np.ndarray:
    """Cubic B-spline coefficients of node samples (*grid, channels), d = 2 or 3 (a copy).

    ``pad`` nodes are added on every side first: ``CUBIC_PAD`` continuing the cubic through
    each edge's last four samples (exact for cubics, so the interpolant near the edge is as
    good as inside), the rest by odd reflection (2 f(edge) - f(inside), which keeps the slope),
    so the mirror boundary of the prefilter is ``pad`` nodes away and breaks no slope.
    """
    v = np.asarray(values, dtype=np.float64)
    if pad:
        cubic = min(pad, CUBIC_PAD)
        for axis in range(v.ndim - 1):
            if v.shape[axis] >= 4:
                v = _extend(v, axis, cubic)
            else:
                v = np.pad(
                    v, [(cubic, cubic) if k == axis else (0, 0) for k in range(v.ndim)], mode="edge"
                )
        if pad > cubic:
            widths = [(pad - cubic, pad - cubic)] * (v.ndim - 1) + [(0, 0)]
            v = np.pad(v, widths, mode="reflect", reflect_type="odd")
    v = np.array(v, dtype=np.float64, order="C")
    with one_caller():
        bspline_prefilter(v.reshape(*v.shape[:2], 1, v.shape[2]) if v.ndim == 3 else v)
    return v


@njit(cache=True, nogil=True, inline="always")
def _stencil(f, n, w, dw):
    """First node of the clamped stencil at index f; its weights and their d/df into w, dw."""
    i = np.int64(np.floor(f))
    i = min(max(i, np.int64(1)), np.int64(n) - 3)
    t = f - i
    s = 1.0 - t
    t2 = t * t
    t3 = t2 * t
    w[0] = s * s * s * (1.0 / 6.0)
    w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) * (1.0 / 6.0)
    w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * (1.0 / 6.0)
    w[3] = t3 * (1.0 / 6.0)
    dw[0] = -0.5 * s * s
    dw[1] = 1.5 * t2 - 2.0 * t
    dw[2] = -1.5 * t2 + t + 0.5
    dw[3] = 0.5 * t2
    return i - 1


@njit(cache=True, nogil=True)
def _eval2(V, geo, x, u, g, w, dw, want_grad):
    """u (2) and grad u (2, 2) of the 2D spline V (n0, n1, 2) at x; False when x escaped."""
    n0, n1 = V.shape[0], V.shape[1]
    f0 = (x[0] - geo[0]) * geo[2]
    f1 = (x[1] - geo[1]) * geo[3]
    inside = geo[4] <= f0 <= geo[6] and geo[5] <= f1 <= geo[7]
    s0 = _stencil(f0, n0, w[0], dw[0])
    s1 = _stencil(f1, n1, w[1], dw[1])
    for k in range(2):
        u[k] = 0.0
        g[k, 0] = 0.0
        g[k, 1] = 0.0
    for a in range(4):
        wa, da = w[0, a], dw[0, a]
        for b in range(4):
            c = wa * w[1, b]
            v0 = V[s0 + a, s1 + b, 0]
            v1 = V[s0 + a, s1 + b, 1]
            u[0] += c * v0
            u[1] += c * v1
            if want_grad:
                gx = da * w[1, b]
                gy = wa * dw[1, b]
                g[0, 0] += gx * v0
                g[0, 1] += gy * v0
                g[1, 0] += gx * v1
                g[1, 1] += gy * v1
    if want_grad:
        for k in range(2):
            g[k, 0] *= geo[2]
            g[k, 1] *= geo[3]
    return inside


@njit(cache=True, nogil=True)
def _eval3(V, geo, x, u, g, w, dw, want_grad):
    """u (3) and grad u (3, 3) of the 3D spline V (n0, n1, n2, 3) at x; False when x escaped."""
    n0, n1, n2 = V.shape[0], V.shape[1], V.shape[2]
    f0 = (x[0] - geo[0]) * geo[3]
    f1 = (x[1] - geo[1]) * geo[4]
    f2 = (x[2] - geo[2]) * geo[5]
    inside = geo[6] <= f0 <= geo[9] and geo[7] <= f1 <= geo[10] and geo[8] <= f2 <= geo[11]
    s0 = _stencil(f0, n0, w[0], dw[0])
    s1 = _stencil(f1, n1, w[1], dw[1])
    s2 = _stencil(f2, n2, w[2], dw[2])
    for k in range(3):
        u[k] = 0.0
        for l in range(3):
            g[k, l] = 0.0
    for a in range(4):
        wa, da = w[0, a], dw[0, a]
        for b in range(4):
            wab = wa * w[1, b]
            dab = da * w[1, b]
            adb = wa * dw[1, b]
            for c in range(4):
                wc = w[2, c]
                cw = wab * wc
                v0 = V[s0 + a, s1 + b, s2 + c, 0]
                v1 = V[s0 + a, s1 + b, s2 + c, 1]
                v2 = V[s0 + a, s1 + b, s2 + c, 2]
                u[0] += cw * v0
                u[1] += cw * v1
                u[2] += cw * v2
                if want_grad:
                    gx = dab * wc
                    gy = adb * wc
                    gz = wab * dw[2, c]
                    g[0, 0] += gx * v0
                    g[0, 1] += gy * v0
                    g[0, 2] += gz * v0
                    g[1, 0] += gx * v1
                    g[1, 1] += gy * v1
                    g[1, 2] += gz * v1
                    g[2, 0] += gx * v2
                    g[2, 1] += gy * v2
                    g[2, 2] += gz * v2
    if want_grad:
        for k in range(3):
            for l in range(3):
                g[k, l] *= geo[3 + l]
    return inside


@njit(cache=True, nogil=True, inline="always")
def _stage_point(x, q, p, stage, dt, kx, kq, xs, qs, with_q):
    """Where stage ``stage`` of RK4 evaluates point p: x + c dt k_prev (and Q likewise)."""
    d = x.shape[1]
    frac = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
    for i in range(d):
        xs[i] = x[p, i] + (frac * dt * kx[stage - 1, i] if stage else 0.0)
        if with_q:
            for j in range(d):
                qs[i, j] = q[p, i, j] + (frac * dt * kq[stage - 1, i, j] if stage else 0.0)


@njit(cache=True, nogil=True, inline="always")
def _stage_rates(stage, u, g, qs, kx, kq, with_q):
    """k_stage: u for x, grad u Q for Q."""
    d = u.shape[0]
    for i in range(d):
        kx[stage, i] = u[i]
        if with_q:
            for j in range(d):
                acc = 0.0
                for l in range(d):
                    acc += g[i, l] * qs[l, j]
                kq[stage, i, j] = acc


@njit(cache=True, nogil=True, inline="always")
def _advance(x, q, p, dt, kx, kq, with_q):
    d = x.shape[1]
    for i in range(d):
        x[p, i] += dt / 6.0 * (kx[0, i] + 2.0 * kx[1, i] + 2.0 * kx[2, i] + kx[3, i])
        if with_q:
            for j in range(d):
                k = kq[0, i, j] + 2.0 * kq[1, i, j] + 2.0 * kq[2, i, j] + kq[3, i, j]
                q[p, i, j] += dt / 6.0 * k


@njit(cache=True, nogil=True, parallel=True)
def _rk4_step2(V0, Vm, V1, geo, x, q, dt, with_q, escaped):
    m = x.shape[0]
    for blk in prange((m + BLOCK - 1) // BLOCK):
        w, dw = np.empty((3, 4)), np.empty((3, 4))
        u, g, xs, qs = np.empty(2), np.empty((2, 2)), np.empty(2), np.empty((2, 2))
        kx, kq = np.empty((4, 2)), np.empty((4, 2, 2))
        for p in range(blk * BLOCK, min(m, (blk + 1) * BLOCK)):
            if escaped[p]:
                continue
            ok = True
            for stage in range(4):
                _stage_point(x, q, p, stage, dt, kx, kq, xs, qs, with_q)
                V = V0 if stage == 0 else (Vm if stage < 3 else V1)
                ok = _eval2(V, geo, xs, u, g, w, dw, with_q) and ok
                _stage_rates(stage, u, g, qs, kx, kq, with_q)
            if ok:
                _advance(x, q, p, dt, kx, kq, with_q)
            else:
                escaped[p] = True


@njit(cache=True, nogil=True, parallel=True)
def _rk4_step3(V0, Vm, V1, geo, x, q, dt, with_q, escaped):
    m = x.shape[0]
    for blk in prange((m + BLOCK - 1) // BLOCK):
        w, dw = np.empty((3, 4)), np.empty((3, 4))
        u, g, xs, qs = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 3))
        kx, kq = np.empty((4, 3)), np.empty((4, 3, 3))
        for p in range(blk * BLOCK, min(m, (blk + 1) * BLOCK)):
            if escaped[p]:
                continue
            ok = True
            for stage in range(4):
                _stage_point(x, q, p, stage, dt, kx, kq, xs, qs, with_q)
                V = V0 if stage == 0 else (Vm if stage < 3 else V1)
                ok = _eval3(V, geo, xs, u, g, w, dw, with_q) and ok
                _stage_rates(stage, u, g, qs, kx, kq, with_q)
            if ok:
                _advance(x, q, p, dt, kx, kq, with_q)
            else:
                escaped[p] = True


def rk4_step(V0, Vm, V1, geo, x, q, dt: float, escaped) -> None:
    """One RK4 step of every point not yet escaped, in place: x (m, d) by u, q (m, d, d) (or
    None) by grad u q; V0, Vm, V1 are the velocity's coefficients at the step's start, middle
    and end (one array thrice for a steady field)."""
    with_q = q is not None
    qq = q if with_q else np.zeros((1, x.shape[1], x.shape[1]))
    kernel = _rk4_step2 if x.shape[1] == 2 else _rk4_step3
    with one_caller():
        kernel(V0, Vm, V1, geo, x, qq, float(dt), with_q, escaped)


@njit(cache=True, nogil=True, inline="always")
def _stencils(V, geo, pts, p, w, dw, s):
    d = pts.shape[1]
    for k in range(d):
        f = (pts[p, k] - geo[k]) * geo[d + k]
        f = min(max(f, 0.0), V.shape[k] - 1.0)
        s[k] = _stencil(f, V.shape[k], w[k], dw[k])


@njit(cache=True, nogil=True, parallel=True)
def _sample2(V, geo, pts, out):
    m, C = pts.shape[0], out.shape[1]
    for blk in prange((m + BLOCK - 1) // BLOCK):
        w, dw, s = np.empty((3, 4)), np.empty((3, 4)), np.empty(3, dtype=np.int64)
        for p in range(blk * BLOCK, min(m, (blk + 1) * BLOCK)):
            _stencils(V, geo, pts, p, w, dw, s)
            for c in range(C):
                out[p, c] = 0.0
            for a in range(4):
                for b in range(4):
                    cw = w[0, a] * w[1, b]
                    for c in range(C):
                        out[p, c] += cw * V[s[0] + a, s[1] + b, c]


@njit(cache=True, nogil=True, parallel=True)
def _sample3(V, geo, pts, out):
    m, C = pts.shape[0], out.shape[1]
    for blk in prange((m + BLOCK - 1) // BLOCK):
        w, dw, s = np.empty((3, 4)), np.empty((3, 4)), np.empty(3, dtype=np.int64)
        for p in range(blk * BLOCK, min(m, (blk + 1) * BLOCK)):
            _stencils(V, geo, pts, p, w, dw, s)
            for c in range(C):
                out[p, c] = 0.0
            for a in range(4):
                for b in range(4):
                    wab = w[0, a] * w[1, b]
                    for e in range(4):
                        cw = wab * w[2, e]
                        for c in range(C):
                            out[p, c] += cw * V[s[0] + a, s[1] + b, s[2] + e, c]


def sample(coefficients: np.ndarray, geo: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The spline of ``coefficients`` (*grid, C) at points (m, d), shape (m, C); points outside
    the grid read its border nodes' stencil."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    out = np.empty((pts.shape[0], coefficients.shape[-1]))
    kernel = _sample2 if pts.shape[1] == 2 else _sample3
    with one_caller():
        kernel(coefficients, np.ascontiguousarray(geo, dtype=np.float64), pts, out)
    return out
