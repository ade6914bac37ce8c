"""The matrix kernel family K_a and its closed-form derivatives.

Notes
-----
With d the dimension, s = 1 / sigma^2, r^2 = |x|^2, phi = exp(-s r^2) and
c = 2 s / (d - 1) (see ``docs/conventions.md``)::

    K_a(x) = A(x) phi,      A(x) = I + a c (x x^T - r^2 I)

which equals ``[(1-a) I + a (c x x^T + (1 - c r^2) I)] phi``.  a = 1 is the
divergence-free kernel, a = 0 the plain Gaussian.  Because A is quadratic in x,
every derivative has a short closed form::

    d_k A_ij    = a c (delta_ik x_j + x_i delta_jk - 2 x_k delta_ij)
    d_l d_k A_ij = a c (delta_ik delta_jl + delta_il delta_jk - 2 delta_kl delta_ij)
    d_k K_ij    = (d_k A_ij - 2 s x_k A_ij) phi
    d_l d_k K_ij = (d_l d_k A_ij - 2 s (x_l d_k A_ij + x_k d_l A_ij)
                    - 2 s delta_kl A_ij + 4 s^2 x_k x_l A_ij) phi

These full tensors are the reference implementation (matrix assembly, tests).
Field evaluation contracts them with momenta directly (see ``field.jet_field``).
Index order: ``dK[..., i, j, k] = d_k K_ij`` and ``ddK[..., i, j, k, l] = d_l d_k K_ij``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["KernelCoefficients", "KernelJet", "kernel_coefficients", "kernel_jet"]


class KernelCoefficients(NamedTuple):
    """Per-pair scalars of the kernel: ``s = 1/sigma^2`` and ``ac = a * 2 s / (d - 1)``."""

    s: np.ndarray
    ac: np.ndarray


class KernelJet(NamedTuple):
    """Kernel values and derivatives at a set of displacements.

    Attributes
    ----------
    K : ndarray, shape (m, d, d)
    dK : ndarray, shape (m, d, d, d), ``dK[:, i, j, k] = d_k K_ij``
    ddK : ndarray, shape (m, d, d, d, d) or None, ``ddK[:, i, j, k, l] = d_l d_k K_ij``
    """

    K: np.ndarray
    dK: np.ndarray
    ddK: np.ndarray | None


def kernel_coefficients(sigma, dim: int, a: float) -> KernelCoefficients:
    """Return ``(s, a c)`` for kernel sizes ``sigma`` (any shape) in dimension ``dim``."""
    sigma = np.asarray(sigma, dtype=float)
    s = 1.0 / (sigma * sigma)
    return KernelCoefficients(s, a * 2.0 * s / (dim - 1))


def kernel_jet(x, sigma, a: float = 1.0, *, second: bool = True) -> KernelJet:
    """Evaluate K_a, its first and (optionally) second derivatives.

    Parameters
    ----------
    x : array_like, shape (m, d)
        Displacements ``point - particle_position``.
    sigma : float or array_like, shape (m,)
        Kernel size for each displacement (per-particle sigma: the particle's own).
    a : float
        Blend between the Gaussian (0) and the divergence-free kernel (1).
    second : bool
        Also compute ``ddK`` (81 numbers per displacement in 3D).

    Returns
    -------
    KernelJet
    """
    x = np.asarray(x, dtype=float)
    m, d = x.shape
    s, ac = kernel_coefficients(np.broadcast_to(np.asarray(sigma, float), (m,)), d, a)
    eye = np.eye(d)
    r2 = np.einsum("mi,mi->m", x, x)
    phi = np.exp(-s * r2)

    A = eye + ac[:, None, None] * (x[:, :, None] * x[:, None, :] - r2[:, None, None] * eye)
    # dA[m, i, j, k] = ac (delta_ik x_j + x_i delta_jk - 2 x_k delta_ij)
    dA = ac[:, None, None, None] * (
        np.einsum("ik,mj->mijk", eye, x)
        + np.einsum("mi,jk->mijk", x, eye)
        - 2.0 * np.einsum("mk,ij->mijk", x, eye)
    )
    K = A * phi[:, None, None]
    two_s = (2.0 * s)[:, None, None, None]
    dK = (dA - two_s * A[:, :, :, None] * x[:, None, None, :]) * phi[:, None, None, None]
    if not second:
        return KernelJet(K, dK, None)

    # ddA[i, j, k, l] = delta_ik delta_jl + delta_il delta_jk - 2 delta_kl delta_ij (times ac)
    ddA0 = (
        np.einsum("ik,jl->ijkl", eye, eye)
        + np.einsum("il,jk->ijkl", eye, eye)
        - 2.0 * np.einsum("kl,ij->ijkl", eye, eye)
    )
    s5 = s[:, None, None, None, None]
    ddK = (
        ac[:, None, None, None, None] * ddA0
        - 2.0
        * s5
        * (
            dA[:, :, :, :, None] * x[:, None, None, None, :]
            + dA[:, :, :, None, :] * x[:, None, None, :, None]
        )
        - 2.0 * s5 * A[:, :, :, None, None] * eye
        + 4.0
        * s5
        * s5
        * A[:, :, :, None, None]
        * (x[:, None, None, :, None] * x[:, None, None, None, :])
    ) * phi[:, None, None, None, None]
    return KernelJet(K, dK, ddK)
