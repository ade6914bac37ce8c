"""Orthonormal bases of sl_d, the trace-free d x d matrices, and trace handling.

The solver expresses mu = sum_f c_f E_f and constrains the gradient through
<E_e, grad u> = sum_il E_e[i][l] grad[i][l]; with an orthonormal basis (Frobenius
inner product) the collocation matrix stays symmetric positive definite.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SL_BASIS", "remove_trace", "to_sl_coords", "from_sl_coords"]


def _sl_basis(dim: int) -> np.ndarray:
    mats = []
    for i in range(dim):
        for j in range(dim):
            if i != j:
                e = np.zeros((dim, dim))
                e[i, j] = 1.0
                mats.append(e)
    # Trace-free diagonals, Gram-Schmidt of diag(e_k - e_{k+1}) with normalisation.
    diag = np.zeros((dim, dim))
    diag[0, 0], diag[1, 1] = 1.0, -1.0
    mats.append(diag / np.sqrt(2.0))
    if dim == 3:
        mats.append(np.diag([1.0, 1.0, -2.0]) / np.sqrt(6.0))
    return np.array(mats)


#: SL_BASIS[d] has shape (d*d - 1, d, d): an orthonormal basis of sl_d.
SL_BASIS = {2: _sl_basis(2), 3: _sl_basis(3)}


def remove_trace(matrices) -> tuple[np.ndarray, np.ndarray]:
    """Split matrices into their trace-free part and the removed trace.

    Parameters
    ----------
    matrices : array_like, shape (..., d, d)

    Returns
    -------
    trace_free : ndarray, shape (..., d, d)
        ``M - trace(M)/d * I``.
    trace : ndarray, shape (...)
        ``trace(M)`` that was removed.
    """
    m = np.asarray(matrices, dtype=float)
    d = m.shape[-1]
    tr = np.trace(m, axis1=-2, axis2=-1)
    return m - (tr / d)[..., None, None] * np.eye(d), tr


def to_sl_coords(matrices) -> np.ndarray:
    """Coordinates of (the trace-free part of) matrices in ``SL_BASIS``: shape (..., d*d-1)."""
    m = np.asarray(matrices, dtype=float)
    return np.einsum("...il,eil->...e", m, SL_BASIS[m.shape[-1]])


def from_sl_coords(coords, dim: int) -> np.ndarray:
    """Matrices from coordinates in ``SL_BASIS``: shape (..., d, d)."""
    return np.einsum("...e,eil->...il", np.asarray(coords, dtype=float), SL_BASIS[dim])
