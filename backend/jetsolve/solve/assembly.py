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

``assemble`` is the numpy reference (the full ``kernel_jet`` tensors per pair).
``assemble_system`` builds the matrix in the form the solver factorises
(dense, upper band or COO) and, unless asked for the reference, fills it with the
compiled contracted blocks of ``_assembly_compiled``; it also picks the particle
order of the band (the given one, or reverse Cuthill-McKee on the particle
graph when that is narrower).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.spatial import cKDTree

from jetsolve.kernel.basis import SL_BASIS
from jetsolve.kernel.gaussian import kernel_jet
from jetsolve.kernel.truncation import cutoff_ratio
from jetsolve.solve import _assembly_compiled
from jetsolve.solve import band as band_solve

__all__ = [
    "BANDED_MAX_WIDTH_FRACTION",
    "BANDED_MAX_BYTES",
    "RCM_WIDTH_FRACTION",
    "BACKENDS",
    "UnknownLayout",
    "unknown_layout",
    "upper_pairs",
    "assemble",
    "bandwidth",
    "AssembledSystem",
    "assemble_system",
    "inner_group",
    "band_column_norms",
]

# Pairs whose blocks are computed at once (3D 1-jet: 81 ddK numbers per pair).
_PAIR_BLOCK = 1 << 15

#: The band form is used while the band is at most this fraction of the unknowns and this many
#: bytes.  Band Cholesky costs ~n w^2 against dense n^3 / 3, so it wins up to w ~ 0.58 n;
#: SuperLU's fill-in is worse than either on particles along a helix whose turns interact.
BANDED_MAX_WIDTH_FRACTION = 0.5
BANDED_MAX_BYTES = 1 << 30
#: Reverse Cuthill-McKee is tried when the given order's band is wider than this fraction of the
#: unknowns, unless it splits into an inner group that ``band`` preconditions with
#: (``inner_group``; the order along a curve is then the one to keep).
RCM_WIDTH_FRACTION = 0.02
#: Accepted values of ``assemble_system(backend=...)``.
BACKENDS = ("auto", "numpy", "numba")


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


def upper_pairs(positions, sigma, tol: float, tree: cKDTree | None = None):
    """Pairs (a, b) with a < b to assemble: all of them for tol = 0, else those within the cutoff.

    The cutoff of a pair is rho_c * max(sigma_a, sigma_b) (``truncation.cutoff_ratio``),
    so the pattern is symmetric.  ``tree``: a cKDTree of the positions, if the caller has
    one.  Returns two int arrays of equal length.
    """
    positions = np.asarray(positions, dtype=float)
    n = positions.shape[0]
    if tol == 0.0:
        return np.triu_indices(n, 1)
    rho = cutoff_ratio(tol)
    tree = cKDTree(positions) if tree is None else tree
    pairs = tree.query_pairs(rho * float(sigma.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    if np.ptp(sigma) > 0:
        dist = np.linalg.norm(positions[i] - positions[j], axis=1)
        keep = dist <= rho * np.maximum(sigma[i], sigma[j])
        i, j = i[keep], j[keep]
    return i, j


def candidate_pairs(positions, sigma, tol: float, dense: bool):
    """Ordered pairs (a, b), a row particle and b a column particle, to assemble.

    With ``dense`` every pair; otherwise the pairs within the truncation radius
    rho_c * max(sigma_a, sigma_b) (kept symmetric), plus the diagonal.
    """
    n = positions.shape[0]
    if dense or tol == 0.0:
        a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        return a.ravel(), b.ravel()
    i, j = upper_pairs(positions, sigma, tol)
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


def bandwidth(layout: UnknownLayout, pair_a, pair_b) -> int:
    """Upper bandwidth in unknowns of the matrix of the given pairs (any order) and the diagonal."""
    width = int(layout.sizes.max(initial=1)) - 1
    if len(pair_a):
        lo = np.minimum(pair_a, pair_b)
        hi = np.maximum(pair_a, pair_b)
        width = max(
            width, int((layout.offsets[hi] + layout.sizes[hi] - 1 - layout.offsets[lo]).max())
        )
    return width


class AssembledSystem(NamedTuple):
    """The collocation matrix in the storage form the solver factorises.

    Attributes
    ----------
    kind : str
        "dense" (ndarray (N, N)), "band" (upper band storage, ndarray (width + 1, N),
        ``band[width + i - j, j] = M[i, j]``, of the matrix in the permuted order) or
        "sparse" (scipy.sparse.coo_matrix (N, N), each entry once).
    matrix : ndarray or scipy.sparse.coo_matrix
    layout : UnknownLayout
        Unknowns of the particles in the order they were given.
    index : ndarray of int, shape (N,), or None
        band: unknown k of the band system is unknown ``index[k]`` of the problem.
    width : int
        band: upper bandwidth; otherwise 0.
    symmetric : bool
        One shared sigma (the matrix is symmetric).
    column_norms : ndarray, shape (N,), or None
        band: the column sums of |M| (band order) when the assembly computed them.
    inner : int or None
        band: width of the inner group of diagonals (``inner_group``).
    """

    kind: str
    matrix: object
    layout: UnknownLayout
    index: np.ndarray | None
    width: int
    symmetric: bool
    column_norms: np.ndarray | None = None
    inner: int | None = None


def assemble_system(
    positions,
    sigma,
    order,
    a: float = 1.0,
    *,
    tol: float = 1e-9,
    dense: bool = False,
    banded: bool = True,
    backend: str = "auto",
    tree: cKDTree | None = None,
) -> AssembledSystem:
    """The collocation matrix as a dense, banded or sparse system (see ``AssembledSystem``).

    Parameters
    ----------
    positions : ndarray, shape (n, d)
    sigma : ndarray, shape (n,)
    order : ndarray of int, shape (n,)
    a : float
    tol : float
        Truncation tolerance of the sparse forms (0: every pair).
    dense : bool
        Every pair into a dense matrix.
    banded : bool
        Allow the band form (shared sigma only), used when its band is narrow:
        at most ``BANDED_MAX_WIDTH_FRACTION`` of the unknowns and ``BANDED_MAX_BYTES``.
    backend : {"auto", "numpy", "numba"}
        "numpy": the reference ``assemble``; "numba" and "auto": ``_assembly_compiled``.
    tree : scipy.spatial.cKDTree, optional
        Of the positions, reused for the pair search.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    fast = _assembly_compiled if backend != "numpy" else None
    positions = np.asarray(positions, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    order = np.asarray(order, dtype=int)
    layout = unknown_layout(order, positions.shape[1])
    symmetric = bool(np.ptp(sigma) == 0) if sigma.size else True
    if dense:
        if fast is None:
            matrix = assemble(positions, sigma, order, a, tol=tol, dense=True)[0]
        else:
            matrix = fast.dense_matrix(
                positions, sigma, order, a, layout.offsets, layout.sizes, layout.total, symmetric
            )
        return AssembledSystem("dense", matrix, layout, None, 0, symmetric)
    pair_a, pair_b = upper_pairs(positions, sigma, tol, tree)
    if banded and symmetric:
        band = _band_system(positions, sigma, order, a, tol, layout, pair_a, pair_b, fast)
        if band is not None:
            return band
    if fast is None:
        matrix = assemble(positions, sigma, order, a, tol=tol, dense=False)[0]
    else:
        rows, cols, vals = fast.coo_matrix(
            positions, sigma, order, a, layout.offsets, layout.sizes, pair_a, pair_b, symmetric
        )
        matrix = sp.coo_matrix((vals, (rows, cols)), shape=(layout.total, layout.total))
    return AssembledSystem("sparse", matrix, layout, None, 0, symmetric)


def _band_system(positions, sigma, order, a, tol, layout, pair_a, pair_b, fast):
    """The band form in the narrower of the given and the RCM particle order (None: too wide)."""
    n = positions.shape[0]
    total = layout.total
    perm = None
    width = bandwidth(layout, pair_a, pair_b)
    inner = inner_group(layout, pair_a, pair_b, width)
    keep = inner <= band_solve.MAX_INNER_FRACTION * width and not _too_wide(width, total)
    if (
        width > RCM_WIDTH_FRACTION * total and not keep
    ):  # the given order (along curves) is usually good
        rcm = reverse_cuthill_mckee(_particle_graph(n, pair_a, pair_b), symmetric_mode=True)
        position = np.empty(n, dtype=np.intp)
        position[rcm] = np.arange(n)  # position[b]: where particle b goes
        rcm_layout = unknown_layout(order[rcm], positions.shape[1])
        rcm_width = bandwidth(rcm_layout, position[pair_a], position[pair_b])
        if rcm_width < width:
            perm, width = rcm, rcm_width
            inner = inner_group(rcm_layout, position[pair_a], position[pair_b], width)
    if _too_wide(width, total):
        return None
    if perm is None:
        index = np.arange(total)
        q, sig, orders, band_layout, pa, pb = positions, sigma, order, layout, pair_a, pair_b
    else:
        q, sig, orders = positions[perm], sigma[perm], order[perm]
        band_layout = unknown_layout(orders, q.shape[1])
        # band unknown k of particle perm[p], local r, is the problem's unknown offsets[perm[p]] + r
        index = np.arange(total) + np.repeat(
            layout.offsets[perm] - band_layout.offsets, band_layout.sizes
        )
        pa, pb = (
            np.minimum(position[pair_a], position[pair_b]),
            np.maximum(position[pair_a], position[pair_b]),
        )
    if fast is not None:
        band, norms = fast.band_matrix(
            q, sig, orders, a, band_layout.offsets, band_layout.sizes, pa, pb, width, total
        )
        return AssembledSystem("band", band, layout, index, width, True, norms, inner)
    coo = assemble(q, sig, orders, a, tol=tol, dense=False)[0]
    upper = coo.row <= coo.col
    band = np.zeros((width + 1, total), order="F")
    band[width + coo.row[upper] - coo.col[upper], coo.col[upper]] = coo.data[upper]
    return AssembledSystem("band", band, layout, index, width, True, None, inner)


def _too_wide(width: int, total: int) -> bool:
    return (
        width + 1 > BANDED_MAX_WIDTH_FRACTION * total or (width + 1) * total * 8 > BANDED_MAX_BYTES
    )


def inner_group(layout: UnknownLayout, pair_a, pair_b, width: int) -> int:
    """Width of the band's inner group of diagonals: up to the first run of at least one particle
    block's size of diagonals that no pair's block reaches (``width`` if there is none).

    Along a curve whose distant parts come close (a helix's turns) the pairs along the curve
    fill the inner diagonals and those across the gap a few outer ones, with nothing between.
    Known from the pairs alone, before the matrix is assembled.
    """
    min_gap = int(layout.sizes.max(initial=1))
    if width < 2 * min_gap:
        return width
    lo_p, hi_p = np.minimum(pair_a, pair_b), np.maximum(pair_a, pair_b)
    # block of (lo, hi): rows off[lo]..off[lo]+size[lo]-1, columns off[hi]..; offsets column - row
    first = np.maximum(layout.offsets[hi_p] - layout.offsets[lo_p] - layout.sizes[lo_p] + 1, 0)
    last = layout.offsets[hi_p] + layout.sizes[hi_p] - 1 - layout.offsets[lo_p]
    cover = np.zeros(width + 2, dtype=np.int64)
    np.add.at(cover, first, 1)
    np.add.at(cover, last + 1, -1)
    covered = np.cumsum(cover[: width + 1]) > 0
    covered[:min_gap] = True  # the diagonal blocks
    empty = np.flatnonzero(~covered)
    if empty.size < min_gap:
        return width
    # the first run of min_gap consecutive empty diagonals
    runs = np.flatnonzero(empty[min_gap - 1 :] - empty[: empty.size - min_gap + 1] == min_gap - 1)
    return int(empty[runs[0]]) - 1 if runs.size else width


def _particle_graph(n, pair_a, pair_b):
    """The symmetric adjacency (CSR) of particles within the cutoff, built without a COO step."""
    rows = np.concatenate([pair_a, pair_b])
    cols = np.concatenate([pair_b, pair_a])
    order = np.argsort(rows, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    return sp.csr_matrix((np.ones(rows.size), cols[order].astype(np.int32), indptr), shape=(n, n))


def band_column_norms(band) -> np.ndarray:
    """Column sums of |M| of a symmetric matrix in upper band storage, shape (N,)."""
    width, total = band.shape[0] - 1, band.shape[1]
    out = np.zeros(total)
    for k in range(width + 1):
        row = np.abs(band[k])  # M[j - width + k, j]
        out += row
        if k < width:
            out[: total - width + k] += row[width - k :]  # the mirrored M[j, j - width + k]
    return out
