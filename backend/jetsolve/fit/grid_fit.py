"""Least-squares fits to samples on a grid without a stored design matrix.

Notes
-----
The problem is the one of ``least_squares``: minimise ``|W (A c - v)|^2 + shift |c|^2``
with 0/1 sample weights W (held-out samples get 0), the unknowns packed by
``assembly.unknown_layout`` (p_b, then the sl_d coordinates of mu_b) and
``shift = ridge * mean(diag(A^T W A))``.  Storing A (``least_squares.design_matrix``: ~D d
entries per sample and particle within reach, 1e9 and more for a 64^3 input) is avoided two
ways, both solved by preconditioned CG on the normal equations to the optimum
(``normal_cg``: the misfit and normal-residual rules, never a plateau rule):

- particles on a full lattice with one sigma and order, weights a product of per-axis
  weights (``lattice_fit``): the normal matrix exactly from per-axis sums, preconditioned by
  two-level Schwarz on exact blocks.  Each product costs a few Kronecker products of small
  tables; the iteration count stays at tens for sigma up to twice the spacing.
- any other particles (``grid_design.GridDesign``): A c (the particles' velocity on the grid)
  and A^T r by compiled sums over the samples, preconditioned by block Jacobi (the D x D
  diagonal blocks of ``A^T W A + shift I``, on every k-th sample for wide kernels).  It
  converges slowly on wide kernels: "auto" takes the sparse direct route when the matrix
  fits, and the report says when ``maxiter`` ended the iteration.

Memory is O(samples + particles) plus the preconditioner (bounded by
``lattice_schwarz.BUDGET_BYTES``).  The condition number reported is the Lanczos estimate
lambda_max / lambda_min of the preconditioned normal matrix from the CG coefficients (a
lower bound), not the 1-norm estimate of the direct solver.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy.linalg import eigvalsh_tridiagonal

from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.lattice_fit import fit_lattice, lattice_problem, schwarz_note
from jetsolve.fit.least_squares import (
    FIT_TOL,
    FitResult,
    fit_least_squares,
    unpack_solution,
    warm_vector,
)
from jetsolve.fit.normal_cg import MISFIT_TOL, RTOL, NormalTrace, normal_cg, stop_reason
from jetsolve.kernel.truncation import cutoff_ratio

__all__ = [
    "MATRIX_FREE_TOL",
    "RTOL",
    "MISFIT_TOL",
    "MAXITER",
    "SPARSE_AUTO_NONZEROS",
    "METHODS",
    "PRECONDITIONERS",
    "block_jacobi_cg",
    "estimated_nonzeros",
    "fit_grid",
    "route",
]

#: Kernel truncation of the sample products (block-Jacobi route) when none is given: cutoff
#: 4.16 sigma instead of FIT_TOL's 4.98 (0.58x the pairs per product).  The fitted field is
#: evaluated untruncated afterwards; the difference is bounded by tol * (sum of particle
#: masses within reach) (``kernel.truncation``), far below the error of a compressing fit.
MATRIX_FREE_TOL = 1e-4
MAXITER = 500
#: "auto" takes the sparse direct route for particles off a lattice while the design matrix
#: stays below this many entries (about 12 bytes each).
SPARSE_AUTO_NONZEROS = 30_000_000
METHODS = ("auto", "sparse", "matrix-free")
#: "schwarz" is the lattice route; "block-jacobi" the sample products on any layout.
PRECONDITIONERS = ("auto", "schwarz", "block-jacobi")


def block_jacobi_cg(
    design: GridDesign,
    v,
    weights=None,
    *,
    ridge: float = 1e-8,
    x0=None,
    rtol: float = RTOL,
    misfit_tol: float = MISFIT_TOL,
    maxiter: int = MAXITER,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
):
    """CG on the normal equations through the sample products, block-Jacobi preconditioned.

    Returns (c, shift, trace).
    """
    shape = (*design.grid.resolution, design.d)
    v = np.asarray(v, float).reshape(shape)
    w = (
        None
        if weights is None
        else np.asarray(weights, float).reshape(design.grid.resolution)[..., None]
    )

    def weigh(x):
        return x if w is None else x * w

    stride = design.gram_stride()
    blocks = design.gram_blocks(None if w is None else w[..., 0], stride)
    diag = blocks[:, np.arange(design.width), np.arange(design.width)][design._valid]
    shift = ridge * float(diag.mean())
    precond = np.linalg.inv(blocks + max(shift, 1e-300) * np.eye(design.width))
    if design.with_mu:
        precond[~design._valid] = 0.0  # keep the unused slots at zero

    def apply_m(s_vec):
        return design.packed(np.einsum("bij,bj->bi", precond, design.padded(s_vec)))

    wv = weigh(v)
    c, trace = normal_cg(
        lambda p: design.rmatvec(weigh(design.matvec(p))),
        apply_m,
        design.rmatvec(wv),
        shift,
        float(np.sum(wv * wv)),
        x0=x0,
        rtol=rtol,
        misfit_tol=misfit_tol,
        maxiter=maxiter,
        progress=progress,
        should_stop=should_stop,
    )
    return c, shift, trace


def _lanczos_condition(trace: NormalTrace) -> float:
    """lambda_max / lambda_min of the CG Lanczos matrix (preconditioned normal matrix)."""
    a = np.array(trace.alphas)
    k = a.size
    if k == 0:
        return float("nan")
    b = np.zeros(k)
    b[: min(k, len(trace.betas))] = trace.betas[:k]
    diag = 1.0 / a
    diag[1:] += b[:-1] / a[:-1]
    off = np.sqrt(np.maximum(b[:-1], 0.0)) / a[:-1]
    ev = eigvalsh_tridiagonal(diag, off) if k > 1 else diag
    lo = float(ev.min())
    return float(ev.max() / lo) if lo > 0 else float("inf")


def estimated_nonzeros(grid: GridSpec, sigma, order, tol: float = FIT_TOL) -> float:
    """Entries the sparse design matrix of a fit on every sample of ``grid`` would store."""
    sig = np.atleast_1d(np.asarray(sigma, float))
    order = np.atleast_1d(np.asarray(order, int))
    d = grid.dim
    radius = cutoff_ratio(tol) * sig
    cell = float(np.prod(grid.spacing))
    ball = (np.pi * radius**2 if d == 2 else 4.0 / 3.0 * np.pi * radius**3) / cell
    per_pair = d * np.where(order == 1, d + d * d - 1, d)
    count = np.broadcast_to(
        np.minimum(ball, np.prod(grid.resolution)) * per_pair,
        np.broadcast_shapes(sig.shape, order.shape),
    )
    return float(count.sum())


def route(
    grid: GridSpec,
    positions,
    sigma,
    order,
    *,
    weights=None,
    method="auto",
    preconditioner="auto",
    warm_start=False,
) -> str:
    """Which way ``fit_grid`` solves: "sparse", "schwarz" (lattice) or "block-jacobi".

    "auto" takes the lattice route whenever the fit is a lattice problem (it reaches the
    optimum in tens of iterations at any size), else the sparse direct route while the
    design matrix stays below ``SPARSE_AUTO_NONZEROS`` entries and there is no warm start,
    else the block-Jacobi products.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if preconditioner not in PRECONDITIONERS:
        raise ValueError(f"preconditioner must be one of {PRECONDITIONERS}, got {preconditioner!r}")
    if method == "sparse":
        return "sparse"
    q = np.asarray(positions, float)
    n = q.shape[0]
    lattice = (
        preconditioner != "block-jacobi"
        and lattice_problem(grid, q, sigma, order, weights) is not None
    )
    if preconditioner == "schwarz" and not lattice:
        raise ValueError(
            "the Schwarz route needs particles on a full regular lattice with one sigma and "
            "order, and sample weights that are a product of per-axis weights"
        )
    if lattice:
        return "schwarz"
    if method == "auto" and not warm_start and preconditioner == "auto":
        small = (
            estimated_nonzeros(
                grid,
                np.broadcast_to(np.asarray(sigma, float), (n,)),
                np.broadcast_to(np.asarray(order, int), (n,)),
            )
            <= SPARSE_AUTO_NONZEROS
        )
        if small:
            return "sparse"
    return "block-jacobi"


def fit_grid(
    grid: GridSpec,
    velocity,
    positions,
    sigma,
    order=0,
    *,
    weights=None,
    method: str = "auto",
    a: float = 1.0,
    ridge: float = 1e-8,
    warm_start: JetField | None = None,
    tol: float | None = None,
    rtol: float = RTOL,
    misfit_tol: float = MISFIT_TOL,
    maxiter: int = MAXITER,
    preconditioner: str = "auto",
    threads: int = 1,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> FitResult:
    """Fit free particles at ``positions`` to the samples of ``grid`` (least squares + ridge).

    Parameters
    ----------
    velocity : array_like, shape (*resolution, d) or (M, d), 'ij' order
    weights : array_like of 0/1, shape resolution or (M,), optional
        Samples with weight 0 are left out (held-out samples of the sigma choice).
    method : {"auto", "sparse", "matrix-free"}
        "sparse" builds the design matrix (``least_squares.fit_least_squares``);
        "matrix-free" never stores it (module Notes); "auto" chooses (``route``).
    warm_start : JetField, optional
        A previous fit at the same positions: the iteration starts from its momenta and mu.
    tol : float, optional
        Kernel truncation of the design matrix or the sample products (default ``FIT_TOL``
        sparse, ``MATRIX_FREE_TOL`` block Jacobi; the lattice route is untruncated).
    rtol, misfit_tol, maxiter : stopping rules of the iteration (``normal_cg``).
    preconditioner : {"auto", "schwarz", "block-jacobi"}
        Matrix-free only: "auto" takes the lattice route (Schwarz) when the fit is a lattice
        problem, the sample products (block Jacobi) otherwise; "schwarz" refuses other
        layouts, "block-jacobi" takes the sample products on any layout.
    threads : int
        Threads of the lattice route's products per iteration (``lattice_fit``); the other
        routes ignore it.
    """
    if ridge < 0:
        raise ValueError(f"ridge must be >= 0, got {ridge}")
    d = grid.dim
    v = np.asarray(velocity, float).reshape(-1, d)
    if v.shape[0] != int(np.prod(grid.resolution)):
        raise ValueError(
            f"velocity must hold {int(np.prod(grid.resolution))} samples of dimension {d}, got "
            f"{np.shape(velocity)}"
        )
    q = np.asarray(positions, float)
    if q.ndim != 2 or q.shape[1] != d or q.shape[0] == 0:
        raise ValueError(f"positions must have shape (n, {d}) with n >= 1, got {q.shape}")
    n = q.shape[0]
    w = None if weights is None else np.asarray(weights, float).reshape(-1)
    if w is not None and (w.shape[0] != v.shape[0] or not np.all((w == 0) | (w == 1))):
        raise ValueError(f"weights must be 0 or 1 for each of the {v.shape[0]} samples")
    if warm_start is not None and (
        warm_start.n != n
        or not np.allclose(warm_start.positions, q, rtol=0, atol=1e-9 * float(np.abs(q).max() + 1))
    ):
        raise ValueError(
            f"the warm start's {warm_start.n} particles do not sit at the {n} positions of this fit"
        )
    way = route(
        grid,
        q,
        sigma,
        order,
        weights=w,
        method=method,
        preconditioner=preconditioner,
        warm_start=warm_start is not None,
    )
    if way == "sparse":
        keep = slice(None) if w is None else np.flatnonzero(w > 0)
        return fit_least_squares(
            grid.points()[keep],
            v[keep],
            q,
            sigma,
            order,
            a=a,
            ridge=ridge,
            warm_start=warm_start,
            tol=tol or FIT_TOL,
            progress=progress,
            should_stop=should_stop,
        )
    started = time.perf_counter()
    sig = np.broadcast_to(np.asarray(sigma, float), (n,)).copy()
    orders = np.broadcast_to(np.asarray(order, int), (n,)).copy()
    design = GridDesign(grid, q, sig, orders, a=a, tol=tol or MATRIX_FREE_TOL)
    x0 = warm_vector(warm_start, design.layout, design.order, d) if warm_start is not None else None
    stops = dict(rtol=rtol, misfit_tol=misfit_tol, maxiter=maxiter)
    if way == "schwarz":
        problem = lattice_problem(grid, q, sigma, order, w)
        c, trace, precond = fit_lattice(
            grid,
            v,
            problem,
            float(sig[0]),
            int(orders[0]),
            a=a,
            ridge=ridge,
            x0=x0,
            threads=threads,
            progress=progress,
            should_stop=should_stop,
            **stops,
        )
        note = schwarz_note(precond)
    else:
        c, _shift, trace = block_jacobi_cg(
            design,
            v,
            w,
            ridge=ridge,
            x0=x0,
            progress=progress,
            should_stop=should_stop,
            **stops,
        )
        note = "block Jacobi"
    momenta, mu = unpack_solution(c, design.layout, design.order, d)
    field = JetField(q, momenta, mu if design.with_mu else None, sig, a=a)
    reason = stop_reason(trace, rtol, maxiter)
    return FitResult(
        field,
        _lanczos_condition(trace),
        f"matrix-free CG, {note}" + ("" if trace.converged else f", stopped at maxiter {maxiter}"),
        len(trace.alphas),
        0,
        converged=trace.converged,
        residuals=tuple(trace.residuals),
        seconds=time.perf_counter() - started,
        stop=reason,
    )
