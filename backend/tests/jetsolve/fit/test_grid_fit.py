"""The matrix-free fit (grid_fit, grid_design, _grid_fit_compiled) against the sparse design
matrix of least_squares."""

import numpy as np
import pytest

from jetsolve.errors import Cancelled
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.grid_fit import fit_grid
from jetsolve.fit.lattice_preconditioner import lattice_counts
from jetsolve.fit.least_squares import FIT_TOL, design_matrix
from jetsolve.geometry.layouts import grid_points

RES = {2: (15, 12), 3: (9, 8, 7)}


def _case(d, order, seed=0, n=13):
    rng = np.random.default_rng(seed)
    grid = GridSpec(RES[d], -np.ones(d), np.ones(d))
    q = rng.uniform(-1.1, 1.1, size=(n, d))  # some outside the box: their sample box is clipped
    sigma = rng.uniform(0.2, 0.5, size=n)  # per-particle sigma: the adjoint uses the particle's own
    orders = rng.integers(0, 2, size=n) if order == "mixed" else order
    return grid, q, sigma, orders


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1, "mixed"])
def test_products_are_the_sparse_matrix_and_its_transpose(d, order):
    grid, q, sigma, orders = _case(d, order)
    A, layout = design_matrix(grid.points(), q, sigma, orders)
    design = GridDesign(grid, q, sigma, orders)
    assert design.layout.total == layout.total
    rng = np.random.default_rng(1)
    c = rng.normal(size=A.shape[1])
    r = rng.normal(size=A.shape[0])
    want_fwd, want_adj = A @ c, A.T @ r
    assert np.abs(design.matvec(c).ravel() - want_fwd).max() <= 1e-12 * np.abs(want_fwd).max()
    assert np.abs(design.rmatvec(r) - want_adj).max() <= 1e-12 * np.abs(want_adj).max()
    # <A c, r> = <c, A^T r>: the two products are adjoint to rounding
    assert (
        abs(design.matvec(c).ravel() @ r - c @ design.rmatvec(r))
        <= 1e-12 * np.abs(want_fwd).max() * np.abs(r).sum()
    )


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1, "mixed"])
def test_gram_blocks_are_the_diagonal_blocks_of_the_normal_matrix(d, order):
    grid, q, sigma, orders = _case(d, order, seed=2)
    weights = (np.random.default_rng(3).random(int(np.prod(grid.resolution))) > 0.2).astype(float)
    A, layout = design_matrix(grid.points(), q, sigma, orders)
    normal = A.T @ (weights.repeat(d)[:, None] * A.toarray())
    blocks = GridDesign(grid, q, sigma, orders).gram_blocks(weights)
    for b in range(q.shape[0]):
        k = layout.sizes[b]
        idx = layout.offsets[b] + np.arange(k)
        assert (
            np.abs(blocks[b][:k, :k] - normal[np.ix_(idx, idx)]).max()
            <= 1e-12 * np.abs(normal).max()
        )


def _smooth_case(d, order):
    """A field of random jets sampled on a grid, particles on a coarser lattice.

    The lattice spacing is ~ sigma / 0.8.
    """
    rng = np.random.default_rng(4 + d)
    res = (24, 24) if d == 2 else (10, 10, 10)
    grid = GridSpec(res, -np.ones(d), np.ones(d))
    src = JetField(rng.uniform(-1, 1, (8, d)), rng.normal(size=(8, d)), None, 0.35)
    v = sample_velocity(src, grid, dtype=float)
    per_axis = 6 if d == 2 else 3
    q = grid_points(-np.ones(d), np.ones(d), counts=[per_axis] * d)
    sigma = 0.8 * 2.0 / per_axis
    weights = (rng.random(int(np.prod(res))) >= 0.15).astype(float)
    return grid, v, q, sigma, weights


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
@pytest.mark.parametrize("preconditioner", ["lattice", "block-jacobi"])
def test_matrix_free_fit_equals_sparse_fit(d, order, preconditioner):
    grid, v, q, sigma, weights = _smooth_case(d, order)
    # 1-jets are worse conditioned: a larger ridge keeps the iteration count of the test small
    kw = dict(
        weights=weights, ridge=1e-6 if order == 0 else 1e-5, tol=FIT_TOL
    )  # the same truncation
    sparse = fit_grid(grid, v, q, sigma, order, method="sparse", **kw)
    free = fit_grid(
        grid,
        v,
        q,
        sigma,
        order,
        method="matrix-free",
        rtol=1e-11,
        maxiter=3000,
        preconditioner=preconditioner,
        **kw,
    )
    assert free.converged and free.iterations > 0 and free.nonzeros == 0
    assert ("lattice FFT" in free.method) == (preconditioner == "lattice")
    x = grid.points()
    a, b = sparse.field.velocity(x), free.field.velocity(x)
    # Same minimiser: the iteration stops at a normal-equation residual of 1e-11 relative,
    # which (condition <= 1e6 at these ridges) leaves <= 1e-5 in the coefficients.
    assert np.abs(a - b).max() <= 1e-6 * np.abs(a).max()
    assert (
        np.abs(free.field.momenta - sparse.field.momenta).max()
        <= 1e-5 * np.abs(sparse.field.momenta).max()
    )
    if order == 1:
        assert np.abs(free.field.mu - sparse.field.mu).max() <= 1e-5 * np.abs(sparse.field.mu).max()
    assert free.condition > 1.0


def _lattice_case(seed=0):
    """Wide eddies sampled on 20^3 samples, 0-jets on a 7^3 lattice at sigma = spacing.

    sigma / h is the one of the plume benchmark.
    """
    rng = np.random.default_rng(seed)
    grid = GridSpec((20, 20, 20), -np.ones(3), np.ones(3))
    src = JetField(
        rng.uniform(-1, 1, (30, 3)), rng.normal(size=(30, 3)), None, rng.uniform(0.15, 0.4, 30)
    )
    q = grid_points(-np.ones(3), np.ones(3), counts=[7, 7, 7])
    return grid, sample_velocity(src, grid, dtype=float), q, 2.0 / 7


def test_lattice_preconditioner_needs_fewer_iterations_for_the_same_answer():
    grid, v, q, sigma = _lattice_case()
    kw = dict(method="matrix-free", ridge=1e-8, rtol=1e-6, maxiter=3000)
    fft = fit_grid(grid, v, q, sigma, 0, preconditioner="lattice", **kw)
    jacobi = fit_grid(grid, v, q, sigma, 0, preconditioner="block-jacobi", **kw)
    assert (
        fft.converged
        and jacobi.converged
        and "lattice FFT" in fft.method
        and "block Jacobi" in jacobi.method
    )
    assert fft.iterations < 0.8 * jacobi.iterations, (fft.iterations, jacobi.iterations)
    x = grid.points()
    a, b = fft.field.velocity(x), jacobi.field.velocity(x)
    scale = np.linalg.norm(v)
    # both stop at the same normal-equation residual: the misfits agree far below the fit error
    assert (
        abs(np.linalg.norm(a - v.reshape(-1, 3)) - np.linalg.norm(b - v.reshape(-1, 3)))
        <= 1e-3 * scale
    )


def test_lattice_detection_and_its_refusal_off_the_lattice():
    q = grid_points(-np.ones(3), np.ones(3), counts=[4, 5, 3])
    assert lattice_counts(q) == (4, 5, 3)
    assert lattice_counts(q[:-1]) is None  # incomplete
    assert lattice_counts(q[::-1]) is None  # not in 'ij' order
    moved = q.copy()
    moved[7, 0] += 0.05
    assert lattice_counts(moved) is None
    grid, v, q7, sigma = _lattice_case()
    with pytest.raises(
        ValueError, match="lattice preconditioner needs particles on a full regular lattice"
    ):
        fit_grid(
            grid, v, q7[:-1], sigma, 0, method="matrix-free", preconditioner="lattice", maxiter=2
        )
    sig = np.full(q7.shape[0], sigma)
    sig[0] *= 1.1  # one sigma per lattice only
    with pytest.raises(ValueError, match="one sigma and order"):
        fit_grid(grid, v, q7, sig, 0, method="matrix-free", preconditioner="lattice", maxiter=2)
    # auto falls back to block Jacobi off the lattice
    assert (
        "block Jacobi"
        in fit_grid(grid, v, q7[:-1], sigma, 0, method="matrix-free", maxiter=2).method
    )
    with pytest.raises(ValueError, match="preconditioner must be one of"):
        fit_grid(grid, v, q7, sigma, 0, method="matrix-free", preconditioner="ilu")


def test_warm_start_converges_in_fewer_iterations_to_the_same_answer():
    grid, v, q, sigma, weights = _smooth_case(3, 0)
    kw = dict(weights=weights, ridge=1e-6, method="matrix-free", maxiter=3000)
    cold = fit_grid(grid, v, q, sigma, 0, rtol=1e-9, **kw)
    x = grid.points()
    want = cold.field.velocity(x)
    # previous fits: a quick one of the same field, and a converged one of a slightly edited field
    quick = fit_grid(grid, v, q, sigma, 0, rtol=1e-3, **kw)
    edited = fit_grid(
        grid,
        v * (1.0 + 1e-3 * np.sin(3.0 * x[:, :1]).reshape(*v.shape[:-1], 1)),
        q,
        sigma,
        0,
        rtol=1e-9,
        **kw,
    )
    for previous in (quick, edited):
        warm = fit_grid(grid, v, q, sigma, 0, rtol=1e-9, warm_start=previous.field, **kw)
        assert warm.converged and cold.converged
        assert warm.iterations < 0.8 * cold.iterations, (warm.iterations, cold.iterations)
        assert np.abs(warm.field.velocity(x) - want).max() <= 1e-6 * np.abs(want).max()


def test_progress_and_cancellation_between_iterations():
    grid, v, q, sigma, weights = _smooth_case(2, 0)
    seen = []
    fit_grid(
        grid, v, q, sigma, 0, method="matrix-free", rtol=1e-8, maxiter=3000, progress=seen.append
    )
    assert seen and all(0.0 <= f <= 1.0 for f in seen) and seen[-1] == pytest.approx(1.0, abs=0.05)
    calls = []

    def stop():
        calls.append(1)
        return len(calls) > 3

    with pytest.raises(Cancelled):
        fit_grid(
            grid, v, q, sigma, 0, method="matrix-free", rtol=1e-12, maxiter=3000, should_stop=stop
        )
    assert len(calls) == 4


def test_iteration_limit_is_reported():
    grid, v, q, sigma, _ = _smooth_case(2, 1)
    fit = fit_grid(grid, v, q, sigma, 1, method="matrix-free", rtol=1e-14, maxiter=3)
    assert fit.iterations == 3 and not fit.converged and "maxiter" in fit.method


def test_bad_inputs_are_refused_with_the_field_named():
    grid, v, q, sigma, _ = _smooth_case(2, 0)
    with pytest.raises(ValueError, match="weights must be 0 or 1"):
        fit_grid(grid, v, q, sigma, weights=np.full(v.shape[:-1], 0.5))
    with pytest.raises(ValueError, match="method must be one of"):
        fit_grid(grid, v, q, sigma, method="dense")
    with pytest.raises(ValueError, match="velocity must hold"):
        fit_grid(grid, v[:-1], q, sigma)
    other = JetField(q[:-1], np.zeros((q.shape[0] - 1, 2)), None, sigma)
    with pytest.raises(ValueError, match="warm start's 35 particles"):
        fit_grid(grid, v, q, sigma, warm_start=other)
