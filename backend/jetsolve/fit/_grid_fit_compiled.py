"""Compiled (numba) per-particle sums over a tensor grid of samples, for the matrix-free fit.

The forward product of the fit (the particles' velocity at the samples) is
``field._pair_sums.grid_velocity``.  This module has the other two sums ``grid_fit``
needs, both parallel over particles (each writes only its own row, so no
reduction across threads) and both over the box of grid samples within the
particle's cutoff radius, with the Gaussian factored into per-axis
exponentials like ``grid_velocity``:

``adjoint``: A^T r.  With x = x_s - q_b, phi = exp(-s_b |x|^2), e = 1 - a c |x|^2
(s, a c of particle b, ``kernel.gaussian.kernel_coefficients``) and the symmetric
K_ij = phi (e delta_ij + a c x_i x_j)::

    P_b[j]    = sum_s K_ij r_s,i                                  (momentum columns)
    G_b[j][k] = -sum_s r_s,i d_k K_ij
              = sum_s phi [ (2 s V_j + 2 a c r_j) x_k - a c x_j r_k - a c (x.r) delta_jk ]

with V = e r + a c (x.r) x.  The mu columns of A are -E_f : dK (``least_squares.design_matrix``),
so their entries of A^T r are <E_f, G_b>, taken by the caller.  The kernel width is the
particle's own sigma: with per-particle sigma A^T r is not the field of some particles at
the samples, hence a kernel of its own rather than ``grid_velocity`` run backwards.

``gram_blocks``: the D x D blocks sum_s w_s B_s^T B_s of the normal matrix on the
diagonal (B_s the d x D block of particle b at sample s: K, then -E_f : dK), on every
``stride``-th sample along each axis (the caller rescales by stride^d); they make the
block-Jacobi preconditioner and the ridge scale.

Truncation is the rule of ``field._pair_sums`` and ``least_squares.design_matrix``: a pair
counts when |x|^2 <= radius_b^2.  Two-dimensional data are run as 3D with one z sample at
z = 0 (every 2D term is the 3D term with x_z = r_z = 0; only a c depends on d).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from jetsolve.field._pair_sums import _LOOP_MATH, _exp_neg

__all__ = ["adjoint", "gram_blocks"]


@njit(cache=True, fastmath=_LOOP_MATH)
def _axis(axis, lo, hi, q, s, d_out, e_out):
    for a in range(hi - lo):
        d_out[a] = axis[lo + a] - q
        e_out[a] = _exp_neg(s * d_out[a] * d_out[a])


@njit(cache=True)
def _z_range(zs, z0, lz, qz, rem):
    """Samples of the z run whose |dz| may be <= sqrt(rem) (one extra each side; the
    exact test stays in the loop): the ball's chord instead of the whole box."""
    if lz == 1:
        return z0, z0 + 1
    hz = zs[1] - zs[0]
    half = np.sqrt(max(rem, 0.0))
    lo = np.int64(np.floor((qz - half - zs[0]) / hz)) - 1
    hi = np.int64(np.ceil((qz + half - zs[0]) / hz)) + 2
    return max(z0, lo), min(z0 + lz, hi)


@njit(cache=True, parallel=True, fastmath=_LOOP_MATH)
def _adjoint_p(xs, ys, zs, Q, S, AC, RC2, LO, HI, R0, R1, R2, out_p):
    for b in prange(Q.shape[0]):
        s = S[b]
        ac = AC[b]
        rc2 = RC2[b]
        x0, y0, z0 = LO[b, 0], LO[b, 1], LO[b, 2]
        lx, ly, lz = HI[b, 0] - x0, HI[b, 1] - y0, HI[b, 2] - z0
        if lx <= 0 or ly <= 0 or lz <= 0:
            continue
        dxs = np.empty(lx)
        dys = np.empty(ly)
        dzs = np.empty(zs.size)
        ex = np.empty(lx)
        ey = np.empty(ly)
        ez = np.empty(zs.size)
        _axis(xs, x0, x0 + lx, Q[b, 0], s, dxs, ex)
        _axis(ys, y0, y0 + ly, Q[b, 1], s, dys, ey)
        _axis(zs, z0, z0 + lz, Q[b, 2], s, dzs[z0:], ez[z0:])
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        for a in range(lx):
            dx = dxs[a]
            for bb in range(ly):
                dy = dys[bb]
                dxy2 = dx * dx + dy * dy
                if dxy2 > rc2:
                    continue
                exy = ex[a] * ey[bb]
                c_lo, c_hi = _z_range(zs, z0, lz, Q[b, 2], rc2 - dxy2)
                ia = np.uint64(x0 + a)
                ib = np.uint64(y0 + bb)
                for c in range(
                    np.uint64(c_lo), np.uint64(c_hi)
                ):  # unsigned: no wraparound checks, vectorises
                    dz = dzs[c]
                    r2 = dxy2 + dz * dz
                    phi = exy * ez[c] if r2 <= rc2 else 0.0
                    r0 = R0[ia, ib, c]
                    r1 = R1[ia, ib, c]
                    rz = R2[ia, ib, c]
                    e = phi * (1.0 - ac * r2)
                    g = phi * ac * (dx * r0 + dy * r1 + dz * rz)
                    p0 += e * r0 + g * dx
                    p1 += e * r1 + g * dy
                    p2 += e * rz + g * dz
        out_p[b, 0] = p0
        out_p[b, 1] = p1
        out_p[b, 2] = p2


@njit(cache=True, parallel=True, fastmath=_LOOP_MATH)
def _adjoint_mu(xs, ys, zs, Q, S, AC, RC2, LO, HI, R0, R1, R2, out_p, out_g):
    for b in prange(Q.shape[0]):
        s = S[b]
        ac = AC[b]
        rc2 = RC2[b]
        x0, y0, z0 = LO[b, 0], LO[b, 1], LO[b, 2]
        lx, ly, lz = HI[b, 0] - x0, HI[b, 1] - y0, HI[b, 2] - z0
        if lx <= 0 or ly <= 0 or lz <= 0:
            continue
        dxs = np.empty(lx)
        dys = np.empty(ly)
        dzs = np.empty(zs.size)
        ex = np.empty(lx)
        ey = np.empty(ly)
        ez = np.empty(zs.size)
        _axis(xs, x0, x0 + lx, Q[b, 0], s, dxs, ex)
        _axis(ys, y0, y0 + ly, Q[b, 1], s, dys, ey)
        _axis(zs, z0, z0 + lz, Q[b, 2], s, dzs[z0:], ez[z0:])
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        g00 = 0.0
        g01 = 0.0
        g02 = 0.0
        g10 = 0.0
        g11 = 0.0
        g12 = 0.0
        g20 = 0.0
        g21 = 0.0
        g22 = 0.0
        ts = 2.0 * s
        for a in range(lx):
            dx = dxs[a]
            for bb in range(ly):
                dy = dys[bb]
                dxy2 = dx * dx + dy * dy
                if dxy2 > rc2:
                    continue
                exy = ex[a] * ey[bb]
                c_lo, c_hi = _z_range(zs, z0, lz, Q[b, 2], rc2 - dxy2)
                ia = np.uint64(x0 + a)
                ib = np.uint64(y0 + bb)
                for c in range(
                    np.uint64(c_lo), np.uint64(c_hi)
                ):  # unsigned: no wraparound checks, vectorises
                    dz = dzs[c]
                    r2 = dxy2 + dz * dz
                    phi = exy * ez[c] if r2 <= rc2 else 0.0
                    r0 = R0[ia, ib, c]
                    r1 = R1[ia, ib, c]
                    rz = R2[ia, ib, c]
                    e = phi * (1.0 - ac * r2)
                    cp = phi * ac
                    g = cp * (dx * r0 + dy * r1 + dz * rz)
                    v0 = e * r0 + g * dx
                    v1 = e * r1 + g * dy
                    v2 = e * rz + g * dz
                    p0 += v0
                    p1 += v1
                    p2 += v2
                    u0 = ts * v0 + 2.0 * cp * r0
                    u1 = ts * v1 + 2.0 * cp * r1
                    u2 = ts * v2 + 2.0 * cp * rz
                    g00 += u0 * dx - cp * dx * r0 - g
                    g01 += u0 * dy - cp * dx * r1
                    g02 += u0 * dz - cp * dx * rz
                    g10 += u1 * dx - cp * dy * r0
                    g11 += u1 * dy - cp * dy * r1 - g
                    g12 += u1 * dz - cp * dy * rz
                    g20 += u2 * dx - cp * dz * r0
                    g21 += u2 * dy - cp * dz * r1
                    g22 += u2 * dz - cp * dz * rz - g
        out_p[b, 0] = p0
        out_p[b, 1] = p1
        out_p[b, 2] = p2
        out_g[b, 0, 0] = g00
        out_g[b, 0, 1] = g01
        out_g[b, 0, 2] = g02
        out_g[b, 1, 0] = g10
        out_g[b, 1, 1] = g11
        out_g[b, 1, 2] = g12
        out_g[b, 2, 0] = g20
        out_g[b, 2, 1] = g21
        out_g[b, 2, 2] = g22


@njit(cache=True, parallel=True, fastmath=_LOOP_MATH)
def _gram(xs, ys, zs, Q, S, AC, RC2, LO, HI, Wt, stride, d, E, out):
    n = Q.shape[0]
    F = E.shape[0]
    D = d + F
    for b in prange(n):
        s = S[b]
        ac = AC[b]
        rc2 = RC2[b]
        ts = 2.0 * s
        B = np.zeros((3, D))
        dK = np.zeros((3, 3, 3))
        acc = np.zeros((D, D))
        for ia in range(LO[b, 0], HI[b, 0], stride):
            dx = xs[ia] - Q[b, 0]
            for ib in range(LO[b, 1], HI[b, 1], stride):
                dy = ys[ib] - Q[b, 1]
                for ic in range(LO[b, 2], HI[b, 2], stride):
                    dz = zs[ic] - Q[b, 2]
                    r2 = dx * dx + dy * dy + dz * dz
                    w = Wt[ia, ib, ic]
                    if r2 > rc2 or w == 0.0:
                        continue
                    phi = _exp_neg(s * r2)
                    e = 1.0 - ac * r2
                    if F == 0:  # 0-jets: the momentum block K^T K only
                        B[0, 0] = phi * (e + ac * dx * dx)
                        B[1, 1] = phi * (e + ac * dy * dy)
                        B[0, 1] = phi * ac * dx * dy
                        B[1, 0] = B[0, 1]
                        B[2, 0] = phi * ac * dz * dx
                        B[2, 1] = phi * ac * dz * dy
                        if d == 3:
                            B[0, 2] = B[2, 0]
                            B[1, 2] = B[2, 1]
                            B[2, 2] = phi * (e + ac * dz * dz)
                        for u in range(D):
                            for v2 in range(u, D):
                                acc[u, v2] += w * (
                                    B[0, u] * B[0, v2] + B[1, u] * B[1, v2] + B[2, u] * B[2, v2]
                                )
                        continue
                    xv = (dx, dy, dz)
                    for i in range(3):
                        for j in range(3):
                            kij = ac * xv[i] * xv[j]
                            if i == j:
                                kij += e
                            if j < d:
                                B[i, j] = phi * kij
                            for k in range(3):
                                v = -ts * xv[k] * kij
                                if i == j:
                                    v -= 2.0 * ac * xv[k]
                                if i == k:
                                    v += ac * xv[j]
                                if j == k:
                                    v += ac * xv[i]
                                dK[i, j, k] = phi * v
                    for f in range(F):
                        for i in range(3):
                            t = 0.0
                            for j in range(3):
                                for k in range(3):
                                    t -= E[f, j, k] * dK[i, j, k]
                            B[i, d + f] = t
                    for u in range(D):
                        for v2 in range(u, D):
                            acc[u, v2] += w * (
                                B[0, u] * B[0, v2] + B[1, u] * B[1, v2] + B[2, u] * B[2, v2]
                            )
        for u in range(D):
            for v2 in range(u, D):
                out[b, u, v2] = acc[u, v2]
                out[b, v2, u] = acc[u, v2]


def adjoint(xs, ys, zs, Q, S, AC, RC2, LO, HI, R, with_mu: bool):
    """(P (n, 3), G (n, 3, 3) or None): see the module notes; arrays padded to 3D."""
    n = Q.shape[0]
    out_p = np.zeros((n, 3))
    parts = [
        np.ascontiguousarray(R[..., k]) for k in range(3)
    ]  # one contiguous array per component
    if not with_mu:
        _adjoint_p(xs, ys, zs, Q, S, AC, RC2, LO, HI, *parts, out_p)
        return out_p, None
    out_g = np.zeros((n, 3, 3))
    _adjoint_mu(xs, ys, zs, Q, S, AC, RC2, LO, HI, *parts, out_p, out_g)
    return out_p, out_g


def gram_blocks(xs, ys, zs, Q, S, AC, RC2, LO, HI, Wt, stride: int, d: int, E):
    """(n, D, D) blocks sum_s w_s B_s^T B_s over every ``stride``-th sample (not rescaled)."""
    n = Q.shape[0]
    out = np.zeros((n, d + E.shape[0], d + E.shape[0]))
    _gram(xs, ys, zs, Q, S, AC, RC2, LO, HI, Wt, int(stride), int(d), np.ascontiguousarray(E), out)
    return out
