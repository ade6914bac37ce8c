"""Least-squares fits to samples on a grid, matrix-free: CGLS with compiled products.

Notes
-----
The problem is the one of ``least_squares``: minimise ``|W (A c - v)|^2 + shift |c|^2``
with 0/1 sample weights W (held-out samples get 0), the unknowns packed by
``assembly.unknown_layout`` (p_b, then the sl_d coordinates of mu_b) and
``shift = ridge * mean(diag(A^T W A))``.  Instead of storing A
(``least_squares.design_matrix``: ~D d entries per sample and particle within reach, 1e9
and more for a 64^3 input with 1-jets), every iteration applies its products
(``grid_design.GridDesign``): A c, the particles' velocity at the grid samples, and A^T r.

The solver is CGLS (CG on the normal equations without forming them).  Preconditioner: for
particles on a full regular lattice with one sigma and order (the grid layout), the normal
matrix of the infinite lattice, a convolution inverted by FFT (``lattice_preconditioner``,
fewer iterations than block Jacobi); otherwise block Jacobi: the D x D diagonal blocks of
``A^T W A + shift I``, computed on every k-th sample per axis for wide kernels
(``GridDesign.gram_stride``).  The blocks also set the ridge scale; the preconditioner
steers the iteration only, the answer does not depend on it.  It stops when
``|A^T W (v - A c) - shift c| <= rtol |A^T W v|`` or after ``maxiter`` iterations, checking
``should_stop`` after every one.  Memory is O(samples + particles); time per iteration is
that of one field evaluation on the grid and one adjoint (about the same).

The condition number reported is the Lanczos estimate lambda_max / lambda_min of the
preconditioned normal matrix from the CG coefficients (a lower bound that converges with
the iterations), not the 1-norm estimate of the direct solver.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigvalsh_tridiagonal

from jetsolve.errors import Cancelled
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.lattice_preconditioner import LatticePreconditioner
from jetsolve.fit.least_squares import (
    FIT_TOL,
    FitResult,
    fit_least_squares,
    unpack_solution,
    warm_vector,
)
from jetsolve.kernel.truncation import cutoff_ratio

__all__ = [
    "MATRIX_FREE_TOL",
    "RTOL",
    "MAXITER",
    "STALL_WINDOW",
    "SPARSE_AUTO_NONZEROS",
    "METHODS",
    "PRECONDITIONERS",
    "CglsTrace",
    "cgls",
    "estimated_nonzeros",
    "fit_grid",
]

#: Kernel truncation of the matrix-free fit when none is given: cutoff 4.16 sigma instead of
#: FIT_TOL's 4.98 (0.58x the pairs per iteration).  The fitted field is evaluated untruncated
#: afterwards; the difference is bounded by tol * (sum of particle masses within reach)
#: (``kernel.truncation``), far below the error of a compressing fit (on the plume benchmark
#: the relative L2 error is the same at tol 1e-7 and 1e-4).
MATRIX_FREE_TOL = 1e-4
#: Default stopping tolerance of CGLS (relative normal-equation residual).
RTOL = 1e-5
MAXITER = 500
#: Iterations over which the stall rule of ``cgls`` measures the misfit's decrease.
STALL_WINDOW = 5
#: "auto" uses the sparse direct path while the design matrix stays below this many entries.
SPARSE_AUTO_NONZEROS = 3_000_000
METHODS = ("auto", "sparse", "matrix-free")
PRECONDITIONERS = ("auto", "lattice", "block-jacobi")


@dataclass
class CglsTrace:
    """What the iteration did: residual norms per iteration and the CG coefficients."""

    residuals: list
    alphas: list
    betas: list
    stalled: bool = False
    preconditioner: str = "block-jacobi"


def cgls(
    design: GridDesign,
    v,
    weights=None,
    *,
    ridge: float = 1e-8,
    x0=None,
    rtol: float = RTOL,
    maxiter: int = MAXITER,
    stall: float = 0.0,
    preconditioner: str = "auto",
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
):
    """Preconditioned CGLS for min |W(A c - v)|^2 + shift |c|^2 (module Notes).

    ``stall`` > 0 also stops when the misfit |W(v - A c)| fell by less than that fraction
    over the last ``STALL_WINDOW`` iterations: for compression the misfit is what counts, and
    on ill-conditioned kernels (sigma ~ spacing) it settles long before the coefficients do.

    Returns (c, iterations, converged, condition estimate, shift, trace); trace.stalled
    says whether the stall rule stopped it.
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

    if preconditioner not in PRECONDITIONERS:
        raise ValueError(f"preconditioner must be one of {PRECONDITIONERS}, got {preconditioner!r}")
    lattice = None
    if preconditioner != "block-jacobi":
        lattice = LatticePreconditioner.build(design, None if w is None else w[..., 0], shift)
        if lattice is None and preconditioner == "lattice":
            raise ValueError(
                "the lattice preconditioner needs particles on a full regular lattice with one "
                "sigma and order"
            )

    def apply_m(s_vec):
        if lattice is not None:
            return lattice.apply(s_vec)
        return design.packed(np.einsum("bij,bj->bi", precond, design.padded(s_vec)))

    c = np.zeros(design.layout.total) if x0 is None else np.array(x0, float)
    r = weigh(v - design.matvec(c)) if x0 is not None else weigh(v.copy())
    s_vec = design.rmatvec(r) - shift * c
    norm0 = (
        float(np.linalg.norm(design.rmatvec(weigh(v))))
        if x0 is not None
        else float(np.linalg.norm(s_vec))
    )
    target = rtol * max(norm0, 1e-300)
    z = apply_m(s_vec)
    p = z.copy()
    gamma = float(s_vec @ z)
    trace = CglsTrace(
        [float(np.linalg.norm(s_vec))],
        [],
        [],
        preconditioner="lattice" if lattice is not None else "block-jacobi",
    )
    misfit = [float(np.linalg.norm(r))]
    iterations = 0
    converged = trace.residuals[-1] <= target
    while not converged and iterations < maxiter:
        if should_stop is not None and should_stop():
            raise Cancelled("fit was cancelled")
        q = weigh(design.matvec(p))
        delta = float(np.vdot(q, q)) + shift * float(p @ p)
        if not delta > 0:
            break
        alpha = gamma / delta
        c += alpha * p
        r -= alpha * q
        s_vec = design.rmatvec(r) - shift * c
        z = apply_m(s_vec)
        gamma_new = float(s_vec @ z)
        beta = gamma_new / gamma if gamma > 0 else 0.0
        trace.alphas.append(alpha)
        trace.betas.append(beta)
        trace.residuals.append(float(np.linalg.norm(s_vec)))
        iterations += 1
        misfit.append(float(np.linalg.norm(r)))
        converged = trace.residuals[-1] <= target
        if (
            stall > 0
            and iterations >= STALL_WINDOW
            and misfit[-1] >= (1.0 - stall) * misfit[-1 - STALL_WINDOW]
        ):
            converged = trace.stalled = True
        if progress is not None:
            done = np.log(
                max(trace.residuals[0], 1e-300) / max(trace.residuals[-1], 1e-300)
            ) / np.log(max(trace.residuals[0], 1e-300) / target)
            progress(float(np.clip(max(done, iterations / maxiter), 0.0, 1.0)))
        gamma = gamma_new
        p = z + beta * p
    return c, iterations, converged, _lanczos_condition(trace), shift, trace


def _lanczos_condition(trace: CglsTrace) -> float:
    """lambda_max / lambda_min of the CG Lanczos matrix (preconditioned normal matrix)."""
    a, b = np.array(trace.alphas), np.array(trace.betas)
    k = a.size
    if k == 0:
        return float("nan")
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
    maxiter: int = MAXITER,
    stall: float = 0.0,
    preconditioner: str = "auto",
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
        "sparse" builds the design matrix (``least_squares.fit_least_squares``); "matrix-free" runs
        CGLS with compiled products (module Notes); "auto" takes the sparse direct path
        while the matrix would stay below ``SPARSE_AUTO_NONZEROS`` entries and there is no
        warm start, the matrix-free one otherwise.
    warm_start : JetField, optional
        A previous fit at the same positions: the iteration starts from its momenta and mu.
    tol : float, optional
        Kernel truncation of the fit (default ``FIT_TOL`` sparse, ``MATRIX_FREE_TOL`` matrix-free).
    rtol, maxiter, stall : stopping rules of CGLS (matrix-free only; ``cgls``).
    preconditioner : {"auto", "lattice", "block-jacobi"}
        Matrix-free only: "auto" takes the lattice FFT preconditioner when the particles form
        a full regular lattice with one sigma and order (``LatticePreconditioner``), block
        Jacobi otherwise; "lattice" refuses other layouts.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if preconditioner not in PRECONDITIONERS:
        raise ValueError(f"preconditioner must be one of {PRECONDITIONERS}, got {preconditioner!r}")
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
    if method == "auto":
        small = (
            estimated_nonzeros(
                grid,
                np.broadcast_to(np.asarray(sigma, float), (n,)),
                np.broadcast_to(np.asarray(order, int), (n,)),
            )
            <= SPARSE_AUTO_NONZEROS
        )
        method = "sparse" if small and warm_start is None else "matrix-free"
    if method == "sparse":
        keep = slice(None) if w is None else np.flatnonzero(w > 0)
        x = grid.points()
        return fit_least_squares(
            x[keep],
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
    design = GridDesign(grid, q, sigma, order, a=a, tol=tol or MATRIX_FREE_TOL)
    x0 = warm_vector(warm_start, design.layout, design.order, d) if warm_start is not None else None
    c, iterations, converged, cond, _shift, trace = cgls(
        design,
        v,
        w,
        ridge=ridge,
        x0=x0,
        rtol=rtol,
        maxiter=maxiter,
        stall=stall,
        preconditioner=preconditioner,
        progress=progress,
        should_stop=should_stop,
    )
    momenta, mu = unpack_solution(c, design.layout, design.order, d)
    field = JetField(q, momenta, mu, design.sigma, a=a)
    note = (", lattice FFT" if trace.preconditioner == "lattice" else ", block Jacobi") + (
        ", misfit stalled"
        if trace.stalled
        else ("" if converged else f", stopped at maxiter {maxiter}")
    )
    return FitResult(
        field,
        cond,
        f"matrix-free CGLS{note}",
        iterations,
        0,
        converged=converged,
        residuals=tuple(trace.residuals),
        seconds=time.perf_counter() - started,
    )
