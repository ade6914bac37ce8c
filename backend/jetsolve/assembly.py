"""Assembly of the collocation matrix of velocity and sl_d-gradient functionals.

Notes
-----
Unknowns per particle b: its momentum p_b (d numbers) and, for a 1-jet, the
coordinates c_b of mu_b = sum_f c_bf E_f in the orthonormal basis ``SL_BASIS``
(d^2 - 1 numbers).  Rows per particle a: u(q_a) (d) and, for a 1-jet,
<E_e, grad u(q_a)> (d^2 - 1).  With x = q_a - q_b and K of size sigma_b the
block of the pair (a, b) is::

    [  K_ij                      -E_f[j][k] d_k K_ij              ]
    [  E_e[i][l] d_l K_ij        -E_e[i][l] E_f[j][k] d_l d_k K_ij ]

For one shared sigma the matrix is symmetric positive definite (a Gram
matrix); per-particle sigma makes it non-symmetric.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from .basis import SL_BASIS
from .kernels import kernel_jet
from .truncation import cutoff_ratio

# Pairs whose blocks are computed at once (3D 1-jet: 81 ddK numbers per pair).
_PAIR_BLOCK = 1 << 15


class UnknownLayout(NamedTuple):
    """Where each particle's unknowns (and rows) sit in the system.

    Attributes
    ----------
    offsets : ndarray, shape (n,)
        First index of particle b's unknowns.
    sizes : ndarray, shape (n,)
        d for a 0-jet, d + d^2 - 1 for a 1-jet.
    total : int
    """

    offsets: np.ndarray
    sizes: np.ndarray
    total: int


def unknown_layout(order, dim: int) -> UnknownLayout:
    """Layout of unknowns for particles of the given orders (array of 0/1)."""
    order = np.asarray(order, dtype=int)
    sizes = np.where(order == 1, dim + dim * dim - 1, dim)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.intp)
    return UnknownLayout(offsets, sizes, int(sizes.sum()))


def pair_blocks(x, sigma_b, a: float, with_gradient: bool) -> np.ndarray:
    """Full blocks for displacements x = q_a - q_b, shape (P, D, D), D = d (+ d^2 - 1)."""
    P, d = x.shape
    jet = kernel_jet(x, sigma_b, a, second=with_gradient)
    if not with_gradient:
        return jet.K
    E = SL_BASIS[d]
    ne = E.shape[0]
    D = d + ne
    out = np.empty((P, D, D))
    out[:, :d, :d] = jet.K
    out[:, :d, d:] = -np.einsum("pijk,fjk->pif", jet.dK, E, optimize=True)
    out[:, d:, :d] = np.einsum("eil,pijl->pej", E, jet.dK, optimize=True)
    out[:, d:, d:] = -np.einsum("eil,fjk,pijkl->pef", E, E, jet.ddK, optimize=True)
    return out


def candidate_pairs(positions, sigma, tol: float, dense: bool):
    """Ordered pairs (a, b), a row particle and b a column particle, to assemble.

    With ``dense`` every pair; otherwise the pairs within the truncation radius
    rho_c * max(sigma_a, sigma_b) (kept symmetric), plus the diagonal.
    """
    n = positions.shape[0]
    if dense or tol == 0.0:
        a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        return a.ravel(), b.ravel()
    rho = cutoff_ratio(tol)
    tree = cKDTree(positions)
    pairs = tree.query_pairs(rho * float(sigma.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    if np.ptp(sigma) > 0:
        dist = np.linalg.norm(positions[i] - positions[j], axis=1)
        keep = dist <= rho * np.maximum(sigma[i], sigma[j])
        i, j = i[keep], j[keep]
    diag = np.arange(n)
    return np.concatenate([i, j, diag]), np.concatenate([j, i, diag])


def assemble(positions, sigma, order, a: float = 1.0, *, tol: float = 1e-9, dense: bool = True):
    """The collocation matrix for particles with the given orders.

    Parameters
    ----------
    positions : ndarray, shape (n, d)
    sigma : ndarray, shape (n,)
    order : ndarray of int, shape (n,)
    a : float
    tol : float
        Truncation tolerance for the sparse form.
    dense : bool
        Return a dense ndarray (all pairs) instead of a COO sparse matrix.

    Returns
    -------
    matrix : ndarray or scipy.sparse.coo_matrix, shape (N, N)
    layout : UnknownLayout
    """
    positions = np.asarray(positions, dtype=float)
    n, d = positions.shape
    layout = unknown_layout(order, d)
    any_first = bool(np.any(np.asarray(order) == 1))
    D = d + d * d - 1 if any_first else d
    ra, cb = candidate_pairs(positions, sigma, tol, dense)
    local = np.arange(D)
    rows_all, cols_all, vals_all = [], [], []
    matrix = np.zeros((layout.total, layout.total)) if dense else None
    for start in range(0, ra.size, _PAIR_BLOCK):
        ia = ra[start : start + _PAIR_BLOCK]
        ib = cb[start : start + _PAIR_BLOCK]
        blocks = pair_blocks(positions[ia] - positions[ib], sigma[ib], a, any_first)
        row_ok = local[None, :] < layout.sizes[ia][:, None]
        col_ok = local[None, :] < layout.sizes[ib][:, None]
        mask = row_ok[:, :, None] & col_ok[:, None, :]
        rows = np.broadcast_to((layout.offsets[ia][:, None] + local)[:, :, None], mask.shape)[mask]
        cols = np.broadcast_to((layout.offsets[ib][:, None] + local)[:, None, :], mask.shape)[mask]
        vals = blocks[mask]
        if dense:
            matrix[rows, cols] = vals
        else:
            rows_all.append(rows)
            cols_all.append(cols)
            vals_all.append(vals)
    if not dense:
        # COO: the banded solver reads it directly; SuperLU converts it (each pair is unique,
        # so there are no duplicate entries to sum).
        matrix = sp.coo_matrix(
            (np.concatenate(vals_all), (np.concatenate(rows_all), np.concatenate(cols_all))),
            shape=(layout.total, layout.total),
        )
    return matrix, layout
