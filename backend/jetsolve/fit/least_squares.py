"""Fitting jet particles to sampled velocities: least squares and exact collocation.

Notes
-----
Least squares (more samples than particles, the compression case) minimises
``|A c - v|^2 + lambda |c|^2`` where row (s, i) of A is the velocity component i
at sample s and column (b, .) an unknown of particle b: its momentum p_b and,
for 1-jets, the sl_d coordinates of mu_b (``assembly.py``).  A is sparse: a
pair (s, b) enters only within the truncation radius of particle b.  The normal
equations ``(A^T A + lambda mean(diag) I) c = A^T v`` are factorised with
SuperLU (up to ``DIRECT_LIMIT`` unknowns) or solved by CG from a warm start.
No dense samples x unknowns matrix is ever built; the sparse A is refused past
``MAX_NONZEROS`` entries (~1.2 GB with its indices) with a message saying how to
shrink it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from jetsolve.errors import Cancelled
from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import SL_BASIS, from_sl_coords, to_sl_coords
from jetsolve.kernel.gaussian import kernel_jet
from jetsolve.kernel.truncation import cutoff_ratio
from jetsolve.solve.assembly import unknown_layout

__all__ = [
    "MAX_NONZEROS",
    "DIRECT_LIMIT",
    "FIT_TOL",
    "FitResult",
    "design_matrix",
    "fit_least_squares",
    "unpack_solution",
    "warm_vector",
]

#: Largest sparse design matrix (stored entries) a fit builds.
MAX_NONZEROS = 100_000_000
#: Above this many unknowns the normal equations are solved by CG instead of SuperLU.
DIRECT_LIMIT = 40_000
#: Kernel truncation used when fitting (relative; looser than evaluation, the fit absorbs it).
FIT_TOL = 1e-7
_SAMPLE_CHUNK = 4096


@dataclass(frozen=True)
class FitResult:
    """Fitted particles and how the solve went.

    Attributes
    ----------
    field : JetField
        Free particles reproducing the samples (momentum and mu filled).
    condition : float
        1-norm condition estimate of the regularised normal matrix (nan for CG).
    method : str
    iterations : int
        CG iterations (0 for a direct solve).
    nonzeros : int
        Stored entries of the sparse design matrix (0 for the matrix-free fit).
    converged : bool
        False when an iterative solve stopped at its iteration limit.
    residuals : tuple of float
        Iterative solves: the normal-equation residual norm before each iteration.
    seconds : float
        Wall time of the solve (matrix-free fits; 0 otherwise).
    stop : str
        How the solve ended, in words ("direct solve", "converged (...)", "not converged:
        ...").
    """

    field: JetField
    condition: float
    method: str
    iterations: int
    nonzeros: int
    converged: bool = True
    residuals: tuple = ()
    seconds: float = 0.0
    stop: str = "direct solve"


def design_matrix(
    samples, positions, sigma, order, a: float = 1.0, tol: float = FIT_TOL, should_stop=None
):
    """Sparse A (M d x N): velocity of every unknown at every sample, truncated.

    Returns
    -------
    A : scipy.sparse.csr_matrix
    layout : assembly.UnknownLayout
    """
    samples = np.asarray(samples, dtype=float)
    q = np.asarray(positions, dtype=float)
    M, d = samples.shape
    n = q.shape[0]
    sig = np.broadcast_to(np.asarray(sigma, float), (n,))
    order = np.broadcast_to(np.asarray(order, int), (n,))
    layout = unknown_layout(order, d)
    radius = cutoff_ratio(tol) * sig
    tree = cKDTree(q)
    E = SL_BASIS[d]
    any_first = bool(np.any(order == 1))
    D = d + (E.shape[0] if any_first else 0)
    rows, cols, vals = [], [], []
    nnz = 0
    for start in range(0, M, _SAMPLE_CHUNK):
        if should_stop is not None and should_stop():
            raise Cancelled("fit was cancelled")
        chunk = samples[start : start + _SAMPLE_CHUNK]
        pairs = cKDTree(chunk).sparse_distance_matrix(
            tree, float(radius.max()), output_type="ndarray"
        )
        keep = pairs["v"] <= radius[pairs["j"]]
        si, pb = pairs["i"][keep].astype(np.intp), pairs["j"][keep].astype(np.intp)
        jet = kernel_jet(chunk[si] - q[pb], sig[pb], a, second=False)
        block = np.empty((si.size, d, D))
        block[:, :, :d] = jet.K
        if any_first:
            block[:, :, d:] = -np.einsum("pijk,fjk->pif", jet.dK, E, optimize=True)
        local = np.arange(D)
        col_ok = local[None, :] < layout.sizes[pb][:, None]  # (P, D)
        mask = np.broadcast_to(col_ok[:, None, :], block.shape)
        r = np.broadcast_to(((start + si)[:, None] * d + np.arange(d))[:, :, None], block.shape)[
            mask
        ]
        c = np.broadcast_to((layout.offsets[pb][:, None] + local)[:, None, :], block.shape)[mask]
        nnz += r.size
        if nnz > MAX_NONZEROS:
            raise ValueError(
                f"the fit would need more than {MAX_NONZEROS:,} matrix entries: use fewer samples "
                "(a coarser input), a larger particle spacing, or a smaller sigma"
            )
        rows.append(r)
        cols.append(c)
        vals.append(block[mask])
    A = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(M * d, layout.total),
    )
    return A, layout


def fit_least_squares(
    samples,
    velocities,
    positions,
    sigma,
    order=0,
    *,
    a: float = 1.0,
    ridge: float = 1e-8,
    warm_start: JetField | None = None,
    tol: float = FIT_TOL,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> FitResult:
    """Fit free particles at ``positions`` to velocity samples (least squares + ridge).

    Parameters
    ----------
    samples : array_like, shape (M, d)
    velocities : array_like, shape (M, d)
    positions : array_like, shape (n, d)
    sigma : float or array_like, shape (n,)
    order : int or array_like of int, shape (n,)
    ridge : float
        Relative Tikhonov weight (times the mean diagonal of A^T A), >= 0.
    warm_start : JetField, optional
        A previous fit at the same positions: CG starts from its momenta.
    """
    samples = np.asarray(samples, dtype=float)
    v = np.asarray(velocities, dtype=float)
    q = np.asarray(positions, dtype=float)
    if samples.ndim != 2 or v.shape != samples.shape:
        raise ValueError(
            f"samples and velocities must both have shape (M, d), got {samples.shape} and {v.shape}"
        )
    if q.ndim != 2 or q.shape[1] != samples.shape[1] or q.shape[0] == 0:
        raise ValueError(
            f"positions must have shape (n, {samples.shape[1]}) with n >= 1, got {q.shape}"
        )
    if ridge < 0:
        raise ValueError(f"ridge must be >= 0, got {ridge}")
    n, d = q.shape
    sig = np.broadcast_to(np.asarray(sigma, float), (n,)).copy()
    order_arr = np.broadcast_to(np.asarray(order, int), (n,)).copy()
    A, layout = design_matrix(samples, q, sig, order_arr, a, tol, should_stop)
    if progress:
        progress(0.5)
    normal = (A.T @ A).tocsc()
    rhs = A.T @ v.ravel()
    shift = ridge * float(normal.diagonal().mean())
    normal = normal + shift * sp.identity(layout.total, format="csc")
    x0 = warm_vector(warm_start, layout, order_arr, d) if warm_start is not None else None
    if layout.total <= DIRECT_LIMIT:
        lu = spla.splu(normal, permc_spec="COLAMD")
        c = lu.solve(rhs)
        op = spla.LinearOperator(
            normal.shape, matvec=lu.solve, rmatvec=lambda b: lu.solve(b, trans="T"), dtype=float
        )
        inv = (
            spla.onenormest(op)
            if layout.total > 4
            else np.abs(lu.solve(np.eye(layout.total))).sum(0).max()
        )
        cond = float(abs(normal).sum(axis=0).max() * inv)
        method, iterations, info = "normal equations, sparse LU", 0, 0
    else:
        count = [0]

        def callback(_):
            count[0] += 1
            if should_stop is not None and should_stop():
                raise Cancelled("fit was cancelled")

        c, info = spla.cg(normal, rhs, x0=x0, rtol=1e-10, maxiter=2000, callback=callback)
        cond, method, iterations = float("nan"), "normal equations, CG", count[0]
        if info != 0:
            method += ", stopped at maxiter 2000"
    if progress:
        progress(1.0)
    momenta, mu = unpack_solution(c, layout, order_arr, d)
    field = JetField(q, momenta, mu, sig, a=a)
    if method.endswith("sparse LU"):
        return FitResult(field, cond, method, iterations, int(A.nnz))
    stop = "converged (residual 1e-10)" if info == 0 else "not converged: stopped at maxiter 2000"
    return FitResult(field, cond, method, iterations, int(A.nnz), info == 0, stop=stop)


def unpack_solution(c, layout, order, d):
    """Momenta (n, d) and mu (n, d, d) from the unknown vector c (``assembly.unknown_layout``)."""
    idx_v = layout.offsets[:, None] + np.arange(d)
    mu = np.zeros((len(order), d, d))
    ones = np.flatnonzero(order == 1)
    if ones.size:
        mu[ones] = from_sl_coords(c[layout.offsets[ones, None] + d + np.arange(d * d - 1)], d)
    return c[idx_v], mu


def warm_vector(field: JetField, layout, order, d) -> np.ndarray:
    """The unknown vector of a previous fit's momenta and mu: an iteration's starting point."""
    x = np.zeros(layout.total)
    x[(layout.offsets[:, None] + np.arange(d)).ravel()] = field.momenta.ravel()
    ones = np.flatnonzero(order == 1)
    if ones.size and field.mu is not None:
        x[(layout.offsets[ones, None] + d + np.arange(d * d - 1)).ravel()] = to_sl_coords(
            field.mu[ones]
        ).ravel()
    return x
