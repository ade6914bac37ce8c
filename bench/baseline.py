"""Straightforward dense numpy baselines the benchmarks compare jetsolve against.

Both use the full kernel tensors of ``jetsolve.kernel.gaussian.kernel_jet`` (K, dK and,
for gradients, ddK) for every pair, with no truncation and no contraction
tricks: the way one would first write the method down.

Notes
-----
Collocation (every particle a 1-jet, one shared sigma), rows and unknowns per
particle ordered (velocity d, sl_d coordinates d^2 - 1), E the ``SL_BASIS``::

    [  K_ij                      -E_f[j][k] d_k K_ij              ]
    [  E_e[i][l] d_l K_ij        -E_e[i][l] E_f[j][k] d_l d_k K_ij ]

Field: ``u_i = sum_b K_ij p_j - mu[j][k] d_k K_ij`` and
``grad_il = sum_b d_l K_ij p_j - mu[j][k] d_l d_k K_ij``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from jetsolve.kernel.basis import SL_BASIS
from jetsolve.kernel.gaussian import kernel_jet

#: Pairs per kernel_jet call (a 3D ddK block is 81 doubles per pair).
PAIR_CHUNK = 1 << 15


class DenseSolution(NamedTuple):
    """Momenta from the dense baseline solve.

    Attributes
    ----------
    momenta : ndarray, shape (n, d)
    mu : ndarray, shape (n, d, d)
    relative_residual : float
        max |M c - rhs| / max |rhs| of the dense system.
    """

    momenta: np.ndarray
    mu: np.ndarray
    relative_residual: float


def collocation_matrix(positions: np.ndarray, sigma: float, a: float = 1.0) -> np.ndarray:
    """Dense collocation matrix of n 1-jets, shape (n D, n D), D = d + d^2 - 1.

    Every one of the n^2 pairs goes through ``kernel_jet(..., second=True)``.
    """
    n, d = positions.shape
    E = SL_BASIS[d]
    D = d + E.shape[0]
    M = np.empty((n, D, n, D))
    rows = max(1, PAIR_CHUNK // n)
    for start in range(0, n, rows):
        qa = positions[start : start + rows]
        k = qa.shape[0]
        x = (qa[:, None, :] - positions[None, :, :]).reshape(k * n, d)
        jet = kernel_jet(x, sigma, a, second=True)
        blk = np.empty((k * n, D, D))
        blk[:, :d, :d] = jet.K
        blk[:, :d, d:] = -np.einsum("pijk,fjk->pif", jet.dK, E)
        blk[:, d:, :d] = np.einsum("eil,pijl->pej", E, jet.dK)
        blk[:, d:, d:] = -np.einsum("eil,fjk,pijkl->pef", E, E, jet.ddK, optimize=True)
        M[start : start + k] = blk.reshape(k, n, D, D).transpose(0, 2, 1, 3)
    return M.reshape(n * D, n * D)


def collocation_rhs(target_velocity: np.ndarray, target_gradient: np.ndarray) -> np.ndarray:
    """Right-hand side (n D,): per particle the velocity then <E_e, gradient>."""
    d = target_velocity.shape[1]
    coords = np.einsum("nil,eil->ne", target_gradient, SL_BASIS[d])
    return np.concatenate([target_velocity, coords], axis=1).ravel()


def dense_solve(
    positions, sigma: float, target_velocity, target_gradient, a: float = 1.0
) -> DenseSolution:
    """Assemble every pair densely and solve with ``numpy.linalg.solve`` (LU)."""
    n, d = positions.shape
    M = collocation_matrix(positions, sigma, a)
    rhs = collocation_rhs(target_velocity, target_gradient)
    c = np.linalg.solve(M, rhs)
    residual = float(np.abs(M @ c - rhs).max() / np.abs(rhs).max())
    c = c.reshape(n, -1)
    mu = np.einsum("nf,fjk->njk", c[:, d:], SL_BASIS[d])
    return DenseSolution(c[:, :d].copy(), mu, residual)


def dense_field(points, positions, momenta, mu, sigma, a: float = 1.0, with_gradient: bool = False):
    """Velocity (m, d) and, optionally, gradient (m, d, d) summing every point-particle pair.

    ``sigma`` is a number or an array of shape (n,); ``mu`` may be None (0-jets).
    """
    points = np.asarray(points, dtype=float)
    m, d = points.shape
    n = positions.shape[0]
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), (n,))
    vel = np.zeros((m, d))
    grad = np.zeros((m, d, d)) if with_gradient else None
    rows = max(1, PAIR_CHUNK // n)
    for start in range(0, m, rows):
        chunk = points[start : start + rows]
        k = chunk.shape[0]
        x = (chunk[:, None, :] - positions[None, :, :]).reshape(k * n, d)
        jet = kernel_jet(x, np.tile(sig, k), a, second=with_gradient)
        K = jet.K.reshape(k, n, d, d)
        dK = jet.dK.reshape(k, n, d, d, d)
        u = np.einsum("cnij,nj->ci", K, momenta)
        if mu is not None:
            u -= np.einsum("cnijk,njk->ci", dK, mu)
        vel[start : start + k] = u
        if with_gradient:
            g = np.einsum("cnijl,nj->cil", dK, momenta)
            if mu is not None:
                g -= np.einsum("cnijkl,njk->cil", jet.ddK.reshape(k, n, d, d, d, d), mu)
            grad[start : start + k] = g
    return vel, grad
