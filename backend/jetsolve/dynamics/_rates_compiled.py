"""Compiled (numba) rates of the jet-particle dynamics: the sums of ``hamiltonian.rates``.

``hamiltonian.py`` is the definition (dense numpy tensors, the test oracle); this module computes
the same u, grad u and p' = -dH/dq at every particle without forming any tensor. Per pair
(a, b), x = q_a - q_b, the field of b at x is, in the regrouping of ``field._pair_loops``::

    u_i     = phi B_i,   B = e0 (p + 2 s w) + x D - a c (v - 2 w)
    grad_il = phi [ a c x_i g_l - x_l R_i + (2 a c + 2 s e0) mu_il - a c mu_li + delta_il D ]

with w = mu x, v = mu^T x, g = p + 2 s (w + v), e0 = 1 - a c r^2, D = a c (x.p - tr mu + 2 s x.w)
and R = 2 a c (p + 2 s w) + 2 s B. The force of the pair is the gradient of its energy
H_ab(x) = P . u(x) + M : grad u(x) (P, M: the momenta of a), which only needs the derivative of
grad u contracted with M, a few matrix-vector products (``_pair_force``). H_ab(x) = H_ba(-x), so
each unordered pair is visited once: p_a' -= F, p_b' += F, and b's field at a and a's at b share
the pair's displacement. 2D runs as 3D with z = 0 (a c is computed with the true d), as in
``field._pair_loops``. The sums are dense: every pair, no truncation, like the reference.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from jetsolve.dynamics.hamiltonian import Rates

__all__ = ["compiled_energy", "compiled_field", "compiled_rates"]


@njit(cache=True, inline="always")
def _source(x, s, ac, p, mu, u, g, w, v, gv, B, R):
    """u and grad u of one source (p, mu) at displacement x; returns (phi, e0, D)."""
    r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
    phi = np.exp(-s * r2)
    ts = 2.0 * s
    xw = 0.0
    xp = 0.0
    for i in range(3):
        w[i] = mu[i, 0] * x[0] + mu[i, 1] * x[1] + mu[i, 2] * x[2]
        v[i] = mu[0, i] * x[0] + mu[1, i] * x[1] + mu[2, i] * x[2]
        xw += x[i] * w[i]
        xp += x[i] * p[i]
    e0 = 1.0 - ac * r2
    D = ac * (xp - (mu[0, 0] + mu[1, 1] + mu[2, 2]) + ts * xw)
    for i in range(3):
        B[i] = e0 * (p[i] + ts * w[i]) + x[i] * D - ac * (v[i] - 2.0 * w[i])
        u[i] = phi * B[i]
        R[i] = 2.0 * ac * (p[i] + ts * w[i]) + ts * B[i]
        gv[i] = p[i] + ts * (w[i] + v[i])
    diag = 2.0 * ac + ts * e0
    for i in range(3):
        for l in range(3):
            value = ac * x[i] * gv[l] - x[l] * R[i] + diag * mu[i, l] - ac * mu[l, i]
            if i == l:
                value += D
            g[i, l] = phi * value
    return phi, e0, D


@njit(cache=True, inline="always")
def _pair_force(x, s, ac, phi, e0, D, p, mu, w, gv, R, g, P, M, F, y, yt):
    """F_m = d_m (P . u + M : grad u) of the source just evaluated by ``_source``."""
    ts = 2.0 * s
    MG = 0.0
    Mmu = 0.0
    ypw = 0.0
    yx = 0.0
    trM = M[0, 0] + M[1, 1] + M[2, 2]
    for i in range(3):
        y[i] = M[i, 0] * x[0] + M[i, 1] * x[1] + M[i, 2] * x[2]
        yt[i] = M[0, i] * x[0] + M[1, i] * x[1] + M[2, i] * x[2]
        for l in range(3):
            MG += M[i, l] * g[i, l]
            Mmu += M[i, l] * mu[i, l]
    for i in range(3):
        ypw += y[i] * (p[i] + ts * w[i])
        yx += y[i] * x[i]
    for m in range(3):
        mu_t_y = mu[0, m] * y[0] + mu[1, m] * y[1] + mu[2, m] * y[2]
        mu_y = mu[m, 0] * y[0] + mu[m, 1] * y[1] + mu[m, 2] * y[2]
        # (dB^T y)_m and (dR^T y)_m, dB_im = d_m B_i, dR_im = d_m R_i
        dbty = (
            -2.0 * ac * x[m] * ypw
            + ts * e0 * mu_t_y
            + D * y[m]
            + ac * yx * gv[m]
            - ac * mu_y
            + 2.0 * ac * mu_t_y
        )
        drty = 2.0 * ac * ts * mu_t_y + ts * dbty
        mq = M[m, 0] * gv[0] + M[m, 1] * gv[1] + M[m, 2] * gv[2]
        spin = 0.0
        mtr = 0.0
        pg = 0.0
        for l in range(3):
            spin += yt[l] * (mu[l, m] + mu[m, l])
            mtr += M[l, m] * R[l]
            pg += P[l] * g[l, m]
        dg = -ts * x[m] * MG + phi * (
            ac * mq + ac * ts * spin - mtr - drty - 2.0 * ac * ts * x[m] * Mmu + trM * ac * gv[m]
        )
        F[m] = pg + dg


@njit(cache=True)
def _sums(q, p, mu, s, ac, u, grad, dp, force):
    n = q.shape[0]
    u[:] = 0.0
    grad[:] = 0.0
    dp[:] = 0.0
    x = np.zeros(3)
    ub = np.empty(3)
    gb = np.empty((3, 3))
    w = np.empty(3)
    v = np.empty(3)
    gv = np.empty(3)
    B = np.empty(3)
    R = np.empty(3)
    F = np.empty(3)
    y = np.empty(3)
    yt = np.empty(3)
    for a in range(n):  # each particle's own kernel: K(0) p and -ddK(0) : mu; no force
        x[:] = 0.0
        _source(x, s, ac, p[a], mu[a], ub, gb, w, v, gv, B, R)
        for i in range(3):
            u[a, i] += ub[i]
            for l in range(3):
                grad[a, i, l] += gb[i, l]
    for a in range(n):
        for b in range(a + 1, n):
            for k in range(3):
                x[k] = q[a, k] - q[b, k]
            phi, e0, D = _source(x, s, ac, p[b], mu[b], ub, gb, w, v, gv, B, R)
            for i in range(3):
                u[a, i] += ub[i]
                for l in range(3):
                    grad[a, i, l] += gb[i, l]
            if force:
                _pair_force(x, s, ac, phi, e0, D, p[b], mu[b], w, gv, R, gb, p[a], mu[a], F, y, yt)
                for k in range(3):
                    dp[a, k] -= F[k]
                    dp[b, k] += F[k]
            for k in range(3):
                x[k] = -x[k]
            _source(x, s, ac, p[a], mu[a], ub, gb, w, v, gv, B, R)
            for i in range(3):
                u[b, i] += ub[i]
                for l in range(3):
                    grad[b, i, l] += gb[i, l]


def _padded(state):
    n, d = state.q.shape
    q = np.zeros((n, 3))
    p = np.zeros((n, 3))
    mu = np.zeros((n, 3, 3))
    q[:, :d] = state.q
    p[:, :d] = state.p
    mu[:, :d, :d] = state.mu
    s = 1.0 / (state.sigma * state.sigma)
    return q, p, mu, s, state.a * 2.0 * s / (d - 1)


def _run(state, force: bool):
    q, p, mu, s, ac = _padded(state)
    n, d = state.q.shape
    u = np.empty((n, 3))
    grad = np.empty((n, 3, 3))
    dp = np.empty((n, 3))
    _sums(q, p, mu, s, ac, u, grad, dp, force)
    return u[:, :d], grad[:, :d, :d], dp[:, :d]


def compiled_field(state):
    """u (n, d) and grad u (n, d, d) at every particle of a ``JetState``."""
    u, grad, _ = _run(state, False)
    return u, grad


def compiled_energy(state) -> float:
    """H = 1/2 sum_a (p_a . u(q_a) + mu_a : grad u(q_a)), as ``hamiltonian.energy``."""
    u, grad, _ = _run(state, False)
    return 0.5 * float(np.einsum("ai,ai->", state.p, u) + np.einsum("ail,ail->", state.mu, grad))


def compiled_rates(state):
    """dq, dp, dmu and grad u at every particle, as ``hamiltonian.rates``."""
    u, grad, dp = _run(state, True)
    g_t = np.swapaxes(grad, 1, 2)
    return Rates(u, dp, state.mu @ g_t - g_t @ state.mu, grad)
