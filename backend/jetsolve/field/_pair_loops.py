"""Compiled loops of one point over a range of the particle table: u and grad u sums.

The maths is the one of ``jet_field._pair_terms`` (see ``jet_field`` Notes)::

    u_i(x)    = sum_b  phi_b B_i,   B = e0 (p + 2 s w) + x D - a c (v - 2 w)
    grad_il   = sum_b  phi_b [ a c x_i (p_l + 2 s (w_l + v_l)) - x_l R_i
                               + (2 a c + 2 s e0) mu_il - a c mu_li + delta_il D ]

with x = point - q_b, r^2 = |x|^2, phi = exp(-s r^2), e0 = 1 - a c r^2,
w = mu x, v = mu^T x, t = trace(mu), D = a c (x.p - t + 2 s x.w) and
R = 2 a c (p + 2 s w) + 2 s B.  These are the same terms as in ``jet_field``,
regrouped; 0-jets (mu = 0) use a loop without the mu terms.

Two dimensions are computed as three with z = 0 (every 2D term is the 3D term
with x_z = p_z = mu_z. = mu_.z = 0; only a c = 2 a s / (d - 1) depends on d, and
it is computed per particle with the true d), so one compiled loop serves both.
Each loop applies the cutoff per pair by a mask (phi = 0 beyond radius_b), so a
range may hold particles out of reach.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from jetsolve.field._exp import _LOOP_MATH, _exp_neg

__all__ = [
    "_KIND_MU_V",
    "_KIND_MU_VG",
    "_KIND_P_V",
    "_KIND_P_VG",
    "_run",
    "_run_mu_v",
    "_run_mu_vg",
    "_run_p_v",
    "_run_p_vg",
]

# What a loop sums: 0-jets or 1-jets, velocity alone or with the gradient.
_KIND_P_V, _KIND_P_VG, _KIND_MU_V, _KIND_MU_VG = 0, 1, 2, 3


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
def _run(kind, x0, x1, x2, T, lo, hi, out, i):
    if kind == _KIND_P_V:
        _run_p_v(x0, x1, x2, T, lo, hi, out, i)
    elif kind == _KIND_P_VG:
        _run_p_vg(x0, x1, x2, T, lo, hi, out, i)
    elif kind == _KIND_MU_V:
        _run_mu_v(x0, x1, x2, T, lo, hi, out, i)
    else:
        _run_mu_vg(x0, x1, x2, T, lo, hi, out, i)
