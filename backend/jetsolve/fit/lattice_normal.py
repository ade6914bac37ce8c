"""The normal matrix of jet particles on a full lattice against a tensor grid of samples,
exactly and without the design matrix: every entry is a sum of products of per-axis sums.

Notes
-----
Every column of the design matrix A (``least_squares.design_matrix``: the velocity of one
unknown of particle b at the samples) is ``phi(x) P(x)`` with x = y - q_b, phi = exp(-s |x|^2)
= prod_k exp(-s x_k^2) and P a polynomial of degree at most 3 per axis (K and its derivatives,
``kernel.gaussian``).  An entry of ``A^T W A`` is then a sum over monomial pairs of products
over the axes of the 1D sums::

    T_k[p, r][i, j] = sum_y w_k(y) (y - q_i)^p (y - q_j)^r exp(-s (y - q_i)^2 - s (y - q_j)^2)

over the samples y of axis k, for the lattice coordinates q_i, q_j of that axis, whenever the
sample weights are a sum of signed products of per-axis weights (``weight_terms``): every
sample (one product of ones), or every sample but a regular sub-grid held out (ones minus
the sub-grid's product), the held-out samples of the sigma choice.
So a product ``N c`` costs d Kronecker products of (4 m) x (4 m) tables (no sample is visited),
and any block of N (a sub-box of the lattice, or the lattice seen through a coarse
interpolation) is a small tensor contraction.  The sums are untruncated: N is the normal
matrix of the exact kernel.
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np

from jetsolve.field.sampling import GridSpec
from jetsolve.kernel.basis import SL_BASIS
from jetsolve.kernel.gaussian import kernel_coefficients
from jetsolve.solve.assembly import unknown_layout

__all__ = ["DEGREE", "LatticeNormal", "column_polynomials", "weight_terms"]

#: Highest power of one coordinate in a column polynomial (x_k^3 in the derivatives of K).
DEGREE = 3
#: Table entries below this fraction of the largest are dropped (far below rounding of N).
_NEGLIGIBLE = 1e-30


def _times(poly: np.ndarray, k: int) -> np.ndarray:
    """``poly`` multiplied by x_k (coefficients indexed by the power of each axis)."""
    out = np.zeros_like(poly)
    src = [slice(None)] * poly.ndim
    dst = [slice(None)] * poly.ndim
    src[k], dst[k] = slice(0, DEGREE), slice(1, DEGREE + 1)
    if np.any(np.take(poly, DEGREE, axis=k)):
        raise ValueError("polynomial degree above DEGREE")  # never: K has degree 2 per axis
    out[tuple(dst)] = poly[tuple(src)]
    return out


def column_polynomials(d: int, order: int, s: float, c: float) -> np.ndarray:
    """P[i, u] with (column u of A)_i = phi(x) P[i, u](x), shape (d, D, 4, ..., 4).

    The columns are the momentum p_u (K[:, u]) and, for 1-jets, the sl_d coordinates of mu
    (-E_f : dK), as in ``least_squares.design_matrix``; ``s, c`` are the kernel coefficients
    (``kernel_coefficients``: s = 1 / sigma^2, c = a 2 s / (d - 1)).
    """
    shape = (DEGREE + 1,) * d
    one = np.zeros(shape)
    one[(0,) * d] = 1.0
    x = [_times(one, k) for k in range(d)]
    r2 = sum(_times(x[k], k) for k in range(d))
    K = [
        [(one - c * r2 if i == j else 0.0) + c * _times(x[i], j) for j in range(d)]
        for i in range(d)
    ]
    columns = [[K[i][u] for u in range(d)] for i in range(d)]
    if order == 1:
        E = SL_BASIS[d]
        for i in range(d):
            dK = [
                [
                    -2.0 * s * _times(K[i][j], k)
                    - (2.0 * c * x[k] if i == j else 0.0)
                    + (c * x[j] if i == k else 0.0)
                    + (c * x[i] if j == k else 0.0)
                    for k in range(d)
                ]
                for j in range(d)
            ]
            for f in range(E.shape[0]):
                col = -sum(E[f, j, k] * dK[j][k] for j in range(d) for k in range(d))
                columns[i].append(col)
    return np.array(columns)


def _product_factors(w: np.ndarray):
    """Per-axis 0/1 factors whose outer product is ``w``, or None."""
    d = w.ndim
    factors = []
    for k in range(d):
        others = tuple(j for j in range(d) if j != k)
        factors.append((w.max(axis=others) > 0).astype(float))
    product = factors[0]
    for f in factors[1:]:
        product = np.multiply.outer(product, f)
    return factors if np.array_equal(product, w) else None


def weight_terms(weights, resolution):
    """0/1 sample weights as a sum of signed products of per-axis weights, or None.

    Returns a list of ``(sign, [w_1, ..., w_d])``: ``[(1, ones)]`` for None, ``[(1, w_k)]``
    for a product (whole planes left out), ``[(1, ones), (-1, h_k)]`` for every sample but
    the product h (a regular sub-grid held out).  None for any other weights.
    """
    res = tuple(int(r) for r in resolution)
    ones = [np.ones(n) for n in res]
    if weights is None:
        return [(1.0, ones)]
    w = np.asarray(weights, float).reshape(res)
    if not np.any(w):
        return None
    if np.all(w == 1):
        return [(1.0, ones)]
    factors = _product_factors(w)
    if factors is not None:
        return [(1.0, factors)]
    held = _product_factors(1.0 - w)
    return None if held is None else [(1.0, ones), (-1.0, held)]


class _Pairs(NamedTuple):
    """The monomial pairs of one velocity component: powers per axis and column coefficients."""

    alpha_powers: np.ndarray  # (pairs, d)
    beta_powers: np.ndarray
    alpha_coef: np.ndarray  # (pairs, D): P[i, u, alpha]
    beta_coef: np.ndarray


def _apply_axis(mats: np.ndarray, y: np.ndarray, k: int) -> np.ndarray:
    """Per pair l, the (m_k, m_k) matrix mats[l] applied along axis k of the tensor y[l]."""
    moved = np.moveaxis(y, k + 1, -1)  # (pairs, ..., m_k)
    out = np.matmul(moved.reshape(moved.shape[0], -1, moved.shape[-1]), mats.transpose(0, 2, 1))
    return np.moveaxis(out.reshape(moved.shape), -1, k + 1)


class LatticeNormal:
    """``N = A^T W A`` of particles at the lattice ``axes`` (one sigma and order), exactly.

    Parameters
    ----------
    grid : GridSpec
        The samples (uniform axes).
    axes : sequence of d arrays
        Lattice coordinates per axis: particle ``(i_1, ..., i_d)`` sits at
        ``(axes[0][i_1], ...)``, in 'ij' order (``Lattice.positions``).
    sigma, order, a : the particles' kernel size, jet order and kernel blend.
    terms : list of (sign, d per-axis 0/1 arrays), optional
        The sample weights (``weight_terms``); every sample by default.
    """

    def __init__(self, grid: GridSpec, axes, sigma: float, order: int, a: float = 1.0, terms=None):
        d = grid.dim
        self.grid, self.d, self.order, self.a = grid, d, int(order), float(a)
        self.sigma = float(sigma)
        self.axes = [np.asarray(ax, float) for ax in axes]
        self.counts = tuple(ax.size for ax in self.axes)
        self.n = int(np.prod(self.counts))
        self.width = int(unknown_layout(np.array([order]), d).sizes[0])
        s, c = (float(v) for v in kernel_coefficients(self.sigma, d, self.a))
        self.poly = column_polynomials(d, self.order, s, c)  # (d, D, 4, ..., 4)
        terms = terms if terms is not None else weight_terms(None, grid.resolution)
        self.signs = [float(sign) for sign, _ in terms]
        self._factors = [[np.asarray(f, float) for f in factors] for _, factors in terms]
        #: per weight term, per axis: T_k[p, r, i, j]
        self.term_tables = [
            [self._axis_table(k, s, factors[k]) for k in range(d)] for _, factors in terms
        ]
        flat = self.poly.reshape(d, self.width, -1)
        self._powers = np.array(list(itertools.product(range(DEGREE + 1), repeat=d)))
        self._pairs = []
        for i in range(d):
            support = np.flatnonzero(np.abs(flat[i]).max(axis=0) > 0)
            a_idx, b_idx = (g.ravel() for g in np.meshgrid(support, support, indexing="ij"))
            self._pairs.append(
                _Pairs(
                    self._powers[a_idx],
                    self._powers[b_idx],
                    flat[i][:, a_idx].T.copy(),
                    flat[i][:, b_idx].T.copy(),
                )
            )
        # C[alpha, beta, u, v] = sum_i P[i, u, alpha] P[i, v, beta]
        self.coupling = np.einsum("iua,ivb->abuv", flat, flat)
        # for matvec: the powers in use (x^0..x^2 for 0-jets, to x^3 for 1-jets), the column
        # polynomials over them, and per term and axis the tables as (P m_k)-square matrices
        nonzero = np.argwhere(np.abs(self.poly) > 0)[:, 2:]
        P = int(nonzero.max()) + 1 if nonzero.size else 1
        self._used_powers = P
        used = self.poly[(slice(None), slice(None)) + (slice(0, P),) * d]
        self._poly_used = [used[i].reshape(self.width, -1) for i in range(d)]
        # a pair costs d products of m_k-square tables, the Kronecker route d of (P m_k)-square
        # ones on P^d times the unknowns per component: P^(d+1) pairs' worth, fewer in practice
        # (one large product against many small ones): measured, pairs win for 3D 0-jets only
        self._kron_cheaper = sum(len(pairs.alpha_coef) for pairs in self._pairs) > P ** (d + 1)
        self._kron_mats = [  # built only for the route matvec takes
            [
                t[:P, :P].transpose(0, 2, 1, 3).reshape(P * m, P * m)
                for t, m in zip(tables, self.counts)
            ]
            for tables in (self.term_tables if self._kron_cheaper else [])
        ]

    def _axis_table(self, k: int, s: float, w) -> np.ndarray:
        """T_k[p, r, i, j] of the module notes, shape (4, 4, m_k, m_k)."""
        y = self.grid.axis(k)
        keep = np.asarray(w, float) > 0
        x = y[keep][None, :] - self.axes[k][:, None]  # (m_k, samples kept)
        g = np.exp(-s * x * x)
        powers = np.stack([g * x**p for p in range(DEGREE + 1)])  # (4, m_k, y)
        table = np.einsum("piy,rjy->prij", powers, powers)
        # far pairs leave subnormal numbers, which make every later product slow
        table[np.abs(table) < _NEGLIGIBLE * np.abs(table).max(initial=0.0)] = 0.0
        return table

    # -- products -----------------------------------------------------------------------

    def tensor(self, c) -> np.ndarray:
        """The unknown vector as (*counts, D) (particles in 'ij' order, unknowns per particle)."""
        return np.asarray(c, float).reshape(*self.counts, self.width)

    def matvec(self, c, pool=None) -> np.ndarray:
        """N c (without any ridge), c of length n * D in particle-major order: by monomial
        pairs when there are few (0-jets), else by per-axis Kronecker factors (1-jets: their
        hundreds of pairs cost several times more).  With ``pool`` (an executor) the d
        velocity components' parts run on it, the first in the calling thread."""
        part = self._component_kron if self._kron_cheaper else self._component_pairs
        C = self.tensor(c)
        if pool is None:
            total = sum(part(i, C) for i in range(self.d))
        else:
            futures = [pool.submit(part, i, C) for i in range(1, self.d)]
            total = part(0, C)
            for f in futures:
                total += f.result()
        return total.reshape(-1)

    def _component_kron(self, i: int, C) -> np.ndarray:
        """Velocity component i's part of N c by Kronecker factors, shape (*counts, D).

        The coefficients of c's column polynomials for component i form a tensor
        X[(b_1, i_1), ..., (b_d, i_d)] (power b_k of axis k at lattice index i_k); per weight
        term, N's part is the Kronecker product of the per-axis tables seen as
        (powers * m_k)-square matrices, applied axis by axis (one matrix product each), and
        the polynomial coefficients take the result back to unknowns.  Every step is a large
        matrix product; zero power pairs cost little next to the batching of small ones.
        """
        d, P = self.d, self._used_powers
        m = self.counts
        coef = self._poly_used[i]  # (D, P^d)
        X = (coef.T @ C.reshape(-1, self.width).T).reshape(*(P,) * d, *m)
        X = X.transpose(*itertools.chain(*((k, d + k) for k in range(d))))
        X = X.reshape(*(P * mk for mk in m))
        Y = None
        for sign, mats in zip(self.signs, self._kron_mats):
            Z = X
            for k in range(d):
                Z = np.moveaxis(np.tensordot(mats[k], Z, axes=([1], [k])), 0, k)
            Y = sign * Z if Y is None else Y + sign * Z
        Y = Y.reshape(*itertools.chain(*((P, mk) for mk in m)))
        Y = Y.transpose(*range(0, 2 * d, 2), *range(1, 2 * d, 2)).reshape(P**d, self.n)
        return (coef @ Y).T.reshape(*m, self.width)

    def _component_pairs(self, i: int, C) -> np.ndarray:
        """Velocity component i's part of N c by monomial pairs, shape (*counts, D).

        Per weight term, every monomial pair (alpha, beta) of component i's column
        polynomials is one Kronecker product of per-axis tables applied to the field of
        beta's coefficients; all pairs go through batched matrix products at once.
        """
        pairs = self._pairs[i]
        out = np.zeros_like(C)
        z = np.einsum("...v,lv->l...", C, pairs.beta_coef)  # (pairs, *counts)
        for sign, tables in zip(self.signs, self.term_tables):
            y = z
            for k in range(self.d):
                mats = tables[k][pairs.alpha_powers[:, k], pairs.beta_powers[:, k]]
                y = _apply_axis(mats, y, k)
            out += sign * np.einsum("l...,lu->...u", y, pairs.alpha_coef)
        return out

    @property
    def tables(self) -> list:
        """Per axis, the tables of every weight term stacked: (terms, 4, 4, m_k, m_k)."""
        return [np.stack([t[k] for t in self.term_tables]) for k in range(self.d)]

    @property
    def kept_fraction(self) -> float:
        """The fraction of the samples with weight 1."""
        total = 0.0
        for sign, factors in zip(self.signs, self._factors):
            total += sign * float(np.prod([f.mean() for f in factors]))
        return total

    def diagonal(self) -> np.ndarray:
        """diag(N), length n * D."""
        d = self.d
        out = np.zeros((*self.counts, self.width))
        nz = np.argwhere(np.abs(self.coupling).max(axis=(2, 3)) > 0)
        for sign, tables in zip(self.signs, self.term_tables):
            diag_tables = [np.einsum("prii->pri", t) for t in tables]  # (4, 4, m_k)
            for a_idx, b_idx in nz:
                pa, pb = self._powers[a_idx], self._powers[b_idx]
                factor = diag_tables[0][pa[0], pb[0]]
                for k in range(1, d):
                    factor = np.multiply.outer(factor, diag_tables[k][pa[k], pb[k]])
                out += sign * factor[..., None] * np.diagonal(self.coupling[a_idx, b_idx])
        return out.reshape(-1)

    # -- dense blocks -------------------------------------------------------------------

    def contracted(self, left, right=None) -> np.ndarray:
        """Dense ``L^T N R`` for per-axis maps: ``left[k]`` is (m_k, e_k), ``right[k]``
        (m_k, f_k) (default ``left``); the result is (prod e_k * D, prod f_k * D) with the
        unknowns of each (reduced) particle together.  A sub-box of the lattice is the map
        of identity columns; a coarse lattice, the columns of its interpolation."""
        right = left if right is None else right
        total = None
        for sign, tables in zip(self.signs, self.term_tables):
            side = [np.einsum("ie,prij,jf->pref", L, t, R) for L, t, R in zip(left, tables, right)]
            part = sign * self._assemble(side)
            total = part if total is None else total + part
        return total

    def _assemble(self, side) -> np.ndarray:
        d, D = self.d, self.width
        shape = (DEGREE + 1,) * d
        C = self.coupling.reshape(*shape, *shape, D, D)
        if d == 2:
            out = np.einsum("pqrsuv,prAa,qsBb->ABuabv", C, side[0], side[1], optimize=True)
        else:
            out = np.einsum(
                "pqrstuUV,psAa,qtBb,ruCc->ABCUabcV", C, side[0], side[1], side[2], optimize=True
            )
        rows = int(np.prod([s.shape[2] for s in side])) * D
        return out.reshape(rows, -1)

    def block(self, ranges, leading: bool = False) -> np.ndarray:
        """Dense N restricted to the sub-box ``ranges`` (one index array per axis); with
        ``leading``, the block of the first weight term only (all samples, when a sub-grid
        is held out)."""
        ranges = [np.asarray(r) for r in ranges]
        total = None
        terms = list(zip(self.signs, self.term_tables))
        for sign, tables in terms[:1] if leading else terms:
            part = sign * self._assemble([t[:, :, r][:, :, :, r] for t, r in zip(tables, ranges)])
            total = part if total is None else total + part
        return total
