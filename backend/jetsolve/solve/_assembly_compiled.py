"""Compiled (numba) assembly of the collocation matrix: contracted pair blocks, no ddK tensor.

Notes
-----
The block of the pair (a, b) is the one of ``assembly.py``::

    [  K_ij                      -E_f[j][k] d_k K_ij              ]
    [  E_e[i][l] d_l K_ij        -E_e[i][l] E_f[j][k] d_l d_k K_ij ]

with x = q_a - q_b and the kernel of sigma_b.  Contracting the closed forms of
``kernel.gaussian`` with the trace-free basis matrices analytically (tr E = 0) gives,
with s = 1/sigma_b^2, a c = a 2 s / (d - 1), e0 = 1 - a c r^2,
A = e0 I + a c x x^T, phi = exp(-s r^2), n_e = E_e x, m_e = E_e^T x and
g_e = a c (m_e - 2 n_e) - 2 s A n_e::

    K          = phi A
    VM[i, f]   = -phi g_f[i]
    GP[e, j]   =  phi g_e[j]
    GM[e, f]   = -phi [ a c (T_ef - 2 delta_ef) - 2 s a c (m_f.n_e + m_e.n_f - 4 n_e.n_f)
                        - 2 s (e0 delta_ef + a c m_e.m_f)
                        + 4 s^2 (e0 n_e.n_f + a c (x.n_e)(x.n_f)) ]

where T_ef = tr(E_e E_f) and delta_ef = <E_e, E_f> (the basis is orthonormal).
That is about a thousand flops per 3D 1-jet pair instead of the 81-number ddK
and its einsums.  Two dimensions are computed as three with z = 0 (x_z and the
basis' z row and column vanish; only a c depends on the true d).

Three storage forms (the band filled in parallel over pairs, each pair owning the
entries it writes; the other two serially): the upper band of LAPACK's ``?pbtrf``
(shared sigma, i.e. symmetric), COO triplets (any sigma) and a dense matrix.  Pairs are
given as a < b; a shared sigma mirrors the (a, b) block into (b, a), per-particle sigma
computes the (b, a) block with sigma_a.  The numpy assembly of ``assembly`` is the
reference; ``tests/jetsolve/solve/test_assembly_compiled.py`` compares the two.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from jetsolve.kernel.basis import SL_BASIS
from jetsolve.kernel.gaussian import kernel_coefficients

__all__ = ["BandMatrix", "band_matrix", "coo_matrix", "dense_matrix", "warm_up"]

#: Pairs per parallel work item (each allocates its own scratch space).
PAIR_CHUNK = 256

# The block's sums may be reassociated and contracted to FMA (entries change at rounding
# level, which the tests allow); NaN/Inf semantics are kept.
_BLOCK_MATH = {"nsz", "arcp", "contract", "reassoc"}


@lru_cache(maxsize=2)
def _basis_entries(dim: int):
    """SL_BASIS[dim] as its non-zero entries, and T_ef = tr(E_e E_f).

    The entries are (i, k, v) with E_e[i][k] = v, at most 3 per matrix (unused slots v = 0).
    """
    E = SL_BASIS[dim]
    ne = E.shape[0]
    ei = np.zeros((ne, 3), dtype=np.int64)
    ek = np.zeros((ne, 3), dtype=np.int64)
    ev = np.zeros((ne, 3))  # unused slots: v = 0
    for e in range(ne):
        for c, (i, k) in enumerate(zip(*np.nonzero(E[e]))):
            ei[e, c], ek[e, c], ev[e, c] = i, k, E[e, i, k]
    return ei, ek, ev, np.ascontiguousarray(np.einsum("eij,fji->ef", E, E))


def _inputs(positions, sigma, order, a, offsets, sizes):
    q = np.asarray(positions, dtype=float)
    n, d = q.shape
    q3 = np.zeros((n, 3))
    q3[:, :d] = q
    s, ac = kernel_coefficients(np.asarray(sigma, dtype=float), d, a)
    one = np.asarray(order) == 1
    return (
        q3,
        np.ascontiguousarray(s, dtype=float),
        np.ascontiguousarray(ac, dtype=float),
        np.ascontiguousarray(one),
        np.ascontiguousarray(offsets, dtype=np.int64),
        np.ascontiguousarray(sizes, dtype=np.int64),
        _basis_entries(d),
        d,
    )


class BandMatrix(NamedTuple):
    """Upper band storage and the matrix's column sums of |M| (its 1-norm is their maximum).

    Attributes
    ----------
    band : ndarray, shape (width + 1, total), Fortran order
    column_norms : ndarray, shape (total,)
    """

    band: np.ndarray
    column_norms: np.ndarray


def band_matrix(
    positions, sigma, order, a, offsets, sizes, pair_a, pair_b, width: int, total: int
) -> BandMatrix:
    """Upper band storage of the shared-sigma matrix: ``band[width + i - j, j] = M[i, j]``, i <= j.

    Parameters
    ----------
    positions : ndarray, shape (n, d)
    sigma : ndarray, shape (n,)
        One value repeated (the band form needs a symmetric matrix).
    order : ndarray of int, shape (n,)
    a : float
    offsets, sizes : ndarray, shape (n,)
        ``assembly.UnknownLayout`` of the particles in this order.
    pair_a, pair_b : ndarray of int, shape (P,)
        The pairs within the cutoff, ``pair_a < pair_b``; the diagonal is added here.
    width : int
        Upper bandwidth in unknowns (``assembly.bandwidth``); every pair must fit in it.
    total : int
        Number of unknowns.

    Returns
    -------
    BandMatrix
    """
    q3, s, ac, one, off, size, basis, d = _inputs(positions, sigma, order, a, offsets, sizes)
    band = np.zeros(
        (width + 1, total), order="F"
    )  # LAPACK's layout: a block's column is contiguous
    pa, pb = _as_i64(pair_a), _as_i64(pair_b)
    sum_a = np.empty((pa.size + off.size, int(size.max(initial=1))))
    sum_b = np.empty_like(sum_a)
    _band_fill(q3, s, ac, one, off, size, *basis, d, pa, pb, width, band, sum_a, sum_b)
    norms = np.zeros(total)
    _band_norms(pa, pb, off, size, sum_a, sum_b, norms)
    return BandMatrix(band, norms)


def coo_matrix(positions, sigma, order, a, offsets, sizes, pair_a, pair_b, symmetric: bool):
    """COO triplets (rows, cols, values) of the matrix: every pair both ways and the diagonal.

    Parameters as in :func:`band_matrix`; ``symmetric`` (shared sigma) mirrors each
    (a, b) block, otherwise the (b, a) block is computed with sigma_a.  Each entry
    appears once (no duplicates to sum).

    Returns
    -------
    rows, cols : ndarray of int64, shape (nnz,)
    values : ndarray, shape (nnz,)
    """
    q3, s, ac, one, off, size, basis, d = _inputs(positions, sigma, order, a, offsets, sizes)
    pa, pb = _as_i64(pair_a), _as_i64(pair_b)
    per_pair = 2 * size[pa] * size[pb]
    start = np.zeros(pa.size + size.size + 1, dtype=np.int64)
    np.cumsum(np.concatenate([per_pair, size * size]), out=start[1:])
    rows = np.empty(start[-1], dtype=np.int64)
    cols = np.empty(start[-1], dtype=np.int64)
    vals = np.empty(start[-1])
    _coo_fill(
        q3, s, ac, one, off, size, *basis, d, pa, pb, bool(symmetric), start, rows, cols, vals
    )
    return rows, cols, vals


def dense_matrix(
    positions, sigma, order, a, offsets, sizes, total: int, symmetric: bool
) -> np.ndarray:
    """The full matrix of every pair (no truncation), shape (total, total).

    ``symmetric`` (shared sigma) computes b >= a and mirrors; otherwise every (a, b).
    """
    q3, s, ac, one, off, size, basis, d = _inputs(positions, sigma, order, a, offsets, sizes)
    out = np.zeros((total, total))
    _dense_fill(q3, s, ac, one, off, size, *basis, d, bool(symmetric), out)
    return out


def warm_up() -> None:
    """Compile (or load from numba's cache) every assembly kernel on a two-particle system."""
    q = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    sigma, order = np.ones(2), np.array([0, 1])
    offsets, sizes = np.array([0, 3]), np.array([3, 11])
    pa, pb = np.array([0]), np.array([1])
    band_matrix(q, sigma, order, 1.0, offsets, sizes, pa, pb, 13, 14)
    coo_matrix(q, sigma, order, 1.0, offsets, sizes, pa, pb, True)
    dense_matrix(q, sigma, order, 1.0, offsets, sizes, 14, True)


def _as_i64(x):
    return np.ascontiguousarray(x, dtype=np.int64)


@njit(cache=True, fastmath=_BLOCK_MATH)
def _block(x, s, ac, d, row_g, col_m, ei, ek, ev, T, A, nv, mv, g, u, w, xn, blk):
    """The (a, b) block for x = q_a - q_b into blk[:Da, :Db] (see module Notes).

    Arrays are passed one by one, not in tuples: unpacking a tuple of arrays costs
    reference counting per call, which costs more than the block's maths.
    """
    ne = T.shape[0]
    r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
    phi = np.exp(-s * r2)
    e0 = 1.0 - ac * r2
    for i in range(3):
        for j in range(3):
            A[i, j] = ac * x[i] * x[j]
        A[i, i] += e0
    for i in range(d):
        for j in range(d):
            blk[i, j] = phi * A[i, j]
    if not (row_g or col_m):
        return
    ts = 2.0 * s
    tsac = ts * ac
    alpha = 4.0 * tsac + 2.0 * ts * s * e0  # 8 s a c + 4 s^2 e0
    beta = 2.0 * ts * s * ac  # 4 s^2 a c
    for e in range(ne):
        for i in range(3):
            nv[e, i] = 0.0
            mv[e, i] = 0.0
        for c in range(3):  # n_e = E_e x, m_e = E_e^T x from the non-zero entries
            nv[e, ei[e, c]] += ev[e, c] * x[ek[e, c]]
            mv[e, ek[e, c]] += ev[e, c] * x[ei[e, c]]
        xn[e] = x[0] * nv[e, 0] + x[1] * nv[e, 1] + x[2] * nv[e, 2]
        for i in range(3):
            an = A[i, 0] * nv[e, 0] + A[i, 1] * nv[e, 1] + A[i, 2] * nv[e, 2]
            g[e, i] = ac * (mv[e, i] - 2.0 * nv[e, i]) - ts * an
            u[e, i] = alpha * nv[e, i] - tsac * mv[e, i]
            w[e, i] = -tsac * (nv[e, i] + mv[e, i])
    if col_m:
        for i in range(d):
            for f in range(ne):
                blk[i, d + f] = -phi * g[f, i]
    if row_g:
        for e in range(ne):
            for j in range(d):
                blk[d + e, j] = phi * g[e, j]
    if row_g and col_m:
        # GM = -phi [a c T_ef + n_e.u_f + m_e.w_f + 4 s^2 a c (x.n_e)(x.n_f)
        #             - (2 a c + 2 s e0) delta_ef],
        # u_f = (8 s a c + 4 s^2 e0) n_f - 2 s a c m_f, w_f = -2 s a c (n_f + m_f):
        # the Notes' terms regrouped
        for e in range(ne):
            for f in range(e, ne):
                val = (
                    ac * T[e, f]
                    + nv[e, 0] * u[f, 0] + nv[e, 1] * u[f, 1] + nv[e, 2] * u[f, 2]
                    + mv[e, 0] * w[f, 0] + mv[e, 1] * w[f, 1] + mv[e, 2] * w[f, 2]
                    + beta * xn[e] * xn[f]
                )  # fmt: skip
                if e == f:
                    val -= 2.0 * ac + ts * e0
                blk[d + e, d + f] = -phi * val
                blk[d + f, d + e] = -phi * val


@njit(cache=True)
def _scratch(ne):
    """x, A, n, m, g, u, w, x.n and the block: per work item, reused for every pair."""
    return (
        np.empty(3),
        np.empty((3, 3)),
        np.empty((ne, 3)),
        np.empty((ne, 3)),
        np.empty((ne, 3)),
        np.empty((ne, 3)),
        np.empty((ne, 3)),
        np.empty(ne),
        np.empty((3 + ne, 3 + ne)),
    )


@njit(cache=True, inline="always")
def _displacement(q3, a, b, x):
    for k in range(3):
        x[k] = q3[a, k] - q3[b, k]


@njit(cache=True, parallel=True)
def _band_fill(q3, s, ac, one, off, size, ei, ek, ev, T, d, pa, pb, width, band, sum_a, sum_b):
    # sum_b[k, c]: sum over the block's rows of |entry| in its column c (a column of b);
    # sum_a[k, r]: the same for the mirrored block's column r (a column of a).  Each work
    # item owns its rows, so the 1-norm needs no second pass over the band.
    n = off.size
    n_pairs = pa.size
    total = n_pairs + n
    chunks = (total + PAIR_CHUNK - 1) // PAIR_CHUNK
    for c in prange(chunks):
        x, A, nv, mv, g, u, w, xn, blk = _scratch(T.shape[0])
        for k in range(c * PAIR_CHUNK, min(total, (c + 1) * PAIR_CHUNK)):
            if k < n_pairs:
                a = pa[k]
                b = pb[k]
            else:
                a = k - n_pairs
                b = a
            _displacement(q3, a, b, x)
            _block(x, s[b], ac[b], d, one[a], one[b], ei, ek, ev, T, A, nv, mv, g, u, w, xn, blk)
            oa = off[a]
            ob = off[b]
            for r in range(size[a]):
                sum_a[k, r] = 0.0
            for cc in range(size[b]):  # column-major: a block column is contiguous in the band
                j = ob + cc
                col = 0.0
                for r in range(size[a]):
                    v = blk[r, cc]
                    col += abs(v)
                    sum_a[k, r] += abs(v)
                    i = oa + r
                    if i <= j:
                        band[width + i - j, j] = v
                sum_b[k, cc] = col


@njit(cache=True)
def _band_norms(pa, pb, off, size, sum_a, sum_b, out):
    n_pairs = pa.size
    for k in range(n_pairs + off.size):
        diagonal = k >= n_pairs
        a = k - n_pairs if diagonal else pa[k]
        b = a if diagonal else pb[k]
        for cc in range(size[b]):
            out[off[b] + cc] += sum_b[k, cc]
        if not diagonal:  # the mirrored block; a diagonal block is counted once, in full
            for r in range(size[a]):
                out[off[a] + r] += sum_a[k, r]


@njit(cache=True)
def _coo_fill(
    q3, s, ac, one, off, size, ei, ek, ev, T, d, pa, pb, symmetric, start, rows, cols, vals
):
    # serial (like _dense_fill): a parallel kernel takes much longer to compile, and the
    # sparse LU that follows this form dwarfs the assembly
    n = off.size
    n_pairs = pa.size
    total = n_pairs + n
    x, A, nv, mv, g, u, w, xn, blk = _scratch(T.shape[0])
    for k in range(total):
        pos = start[k]
        diagonal = k >= n_pairs
        a = k - n_pairs if diagonal else pa[k]
        b = a if diagonal else pb[k]
        mirror = symmetric and not diagonal
        # blocks (a, b) and, per-particle sigma, (b, a) with sigma_a; one call site
        # of _block keeps the compiled code (and its compile time) small
        for t in range(1 if diagonal or symmetric else 2):
            ra = a if t == 0 else b
            cb = b if t == 0 else a
            _displacement(q3, ra, cb, x)
            _block(
                x,
                s[cb],
                ac[cb],
                d,
                one[ra],
                one[cb],
                ei,
                ek,
                ev,
                T,
                A,
                nv,
                mv,
                g,
                u,
                w,
                xn,
                blk,
            )
            for r in range(size[ra]):
                for cc in range(size[cb]):
                    rows[pos] = off[ra] + r
                    cols[pos] = off[cb] + cc
                    vals[pos] = blk[r, cc]
                    pos += 1
            if mirror:
                for r in range(size[ra]):
                    for cc in range(size[cb]):
                        rows[pos] = off[cb] + cc
                        cols[pos] = off[ra] + r
                        vals[pos] = blk[r, cc]
                        pos += 1


@njit(cache=True)
def _dense_fill(q3, s, ac, one, off, size, ei, ek, ev, T, d, symmetric, out):
    n = off.size
    x, A, nv, mv, g, u, w, xn, blk = _scratch(T.shape[0])
    for a in range(n):
        for b in range(a if symmetric else 0, n):
            _displacement(q3, a, b, x)
            _block(x, s[b], ac[b], d, one[a], one[b], ei, ek, ev, T, A, nv, mv, g, u, w, xn, blk)
            for r in range(size[a]):
                for cc in range(size[b]):
                    out[off[a] + r, off[b] + cc] = blk[r, cc]
            if symmetric and b > a:
                for cc in range(size[b]):
                    for r in range(size[a]):
                        out[off[b] + cc, off[a] + r] = blk[r, cc]
