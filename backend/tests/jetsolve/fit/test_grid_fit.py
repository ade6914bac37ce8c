"""The matrix-free fits (grid_fit: the lattice route of lattice_normal / lattice_schwarz and the
sample products of grid_design / _grid_fit_compiled) against the sparse design matrix of
least_squares."""

import numpy as np
import pytest

from jetsolve.errors import Cancelled
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.grid_fit import fit_grid, route
from jetsolve.fit.lattice_fit import lattice_problem
from jetsolve.fit.lattice_normal import LatticeNormal, weight_terms
from jetsolve.fit.least_squares import FIT_TOL, design_matrix
from jetsolve.fit.sigma_sweep import holdout_weights
from jetsolve.geometry.layouts import grid_points, poisson_disk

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
    weights = holdout_weights(res, 0.15, seed=d)  # a held-out sub-grid, as the sigma sweep's
    return grid, v, q, sigma, weights


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
@pytest.mark.parametrize("held_out", ["none", "planes", "sub-grid"])
def test_lattice_normal_matrix_is_the_design_matrix_normal_matrix(d, order, held_out):
    res = (13, 11) if d == 2 else (9, 8, 7)
    grid = GridSpec(res, -np.ones(d), np.ones(d))
    counts = (5, 4) if d == 2 else (4, 3, 3)
    q = grid_points(-1.1 * np.ones(d), 1.05 * np.ones(d), counts=counts)  # some past the box
    w = np.ones(res)
    if held_out == "planes":
        w[2] = 0.0
        w[:, 3] = 0.0
    elif held_out == "sub-grid":
        w = holdout_weights(res, 0.2, seed=1).reshape(res)
    A, _ = design_matrix(grid.points(), q, 0.45, order, a=0.7, tol=1e-16)
    normal = A.T @ (w.reshape(-1).repeat(d)[:, None] * A.toarray())
    terms = weight_terms(w, res)
    assert len(terms) == {"none": 1, "planes": 1, "sub-grid": 2}[held_out]
    axes = [np.unique(q[:, k]) for k in range(d)]
    exact = LatticeNormal(grid, axes, 0.45, order, a=0.7, terms=terms)
    c = np.random.default_rng(0).normal(size=normal.shape[0])
    scale = np.abs(normal).max()
    assert np.abs(exact.matvec(c) - normal @ c).max() <= 1e-12 * np.abs(normal @ c).max()
    assert np.abs(exact.diagonal() - np.diag(normal)).max() <= 1e-12 * scale
    assert np.abs(exact.contracted([np.eye(m) for m in counts]) - normal).max() <= 1e-12 * scale
    ranges = [np.arange(1, 3)] + [np.arange(0, 2)] * (d - 1)
    index = np.ravel_multi_index(np.meshgrid(*ranges, indexing="ij"), counts).ravel()
    unknowns = (index[:, None] * exact.width + np.arange(exact.width)).ravel()
    assert np.abs(exact.block(ranges) - normal[np.ix_(unknowns, unknowns)]).max() <= 1e-12 * scale


def test_weights_of_another_kind_are_no_lattice_problem():
    res = (12, 10)
    assert weight_terms(None, res)[0][0] == 1.0
    random = (np.random.default_rng(0).random(res) > 0.2).astype(float)
    assert weight_terms(random, res) is None
    grid = GridSpec(res, -np.ones(2), np.ones(2))
    q = grid_points(-np.ones(2), np.ones(2), counts=[4, 3])
    assert lattice_problem(grid, q, 0.5, 0, random) is None
    assert lattice_problem(grid, q, 0.5, 0, holdout_weights(res, 0.15, 0)) is not None


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
@pytest.mark.parametrize("preconditioner", ["schwarz", "block-jacobi"])
def test_matrix_free_fit_equals_sparse_fit(d, order, preconditioner):
    grid, v, q, sigma, weights = _smooth_case(d, order)
    kw = dict(weights=weights, ridge=1e-6 if order == 0 else 1e-5, tol=FIT_TOL)
    sparse = fit_grid(grid, v, q, sigma, order, method="sparse", **kw)
    free = fit_grid(
        grid,
        v,
        q,
        sigma,
        order,
        method="matrix-free",
        rtol=1e-11,
        misfit_tol=1e-14,
        maxiter=3000,
        preconditioner=preconditioner,
        **kw,
    )
    assert free.converged and free.iterations > 0 and free.nonzeros == 0
    assert ("Schwarz" in free.method) == (preconditioner == "schwarz")
    x = grid.points()
    a, b = sparse.field.velocity(x), free.field.velocity(x)
    # Same minimiser (the lattice route is untruncated, the sparse one at FIT_TOL)
    assert np.abs(a - b).max() <= 1e-5 * np.abs(a).max()
    assert free.condition > 1.0


def _jetsolve_field(d, seed=0):
    """Eddies of a random JetField plus a compressible part, sampled on a small grid."""
    rng = np.random.default_rng(seed)
    n = 28 if d == 2 else 14
    grid = GridSpec((n,) * d, np.zeros(d), np.full(d, float(n)))
    src = JetField(
        rng.uniform(1, n - 1, (30, d)), rng.normal(size=(30, d)), None, rng.uniform(1.0, 4.0, 30)
    )
    v = sample_velocity(src, grid, dtype=float)
    v[..., 0] += 0.3 * np.sin(grid.points()[:, 0] / 3.0).reshape(v.shape[:-1])
    return grid, v


def _misfit(fit, grid, v):
    d = grid.dim
    got = fit.field.velocity(grid.points())
    return np.linalg.norm(got - v.reshape(-1, d)) / np.linalg.norm(v)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
def test_auto_reaches_the_least_squares_optimum_of_the_direct_route(d, order):
    """Wide kernels (sigma 1.5 spacings), where a plateau rule used to stop 35 % short."""
    grid, v = _jetsolve_field(d)
    m = (9 if order == 0 else 6) if d == 2 else (5 if order == 0 else 3)
    q = grid_points(grid.bounds_min, grid.bounds_max, counts=[m] * d)
    sigma = 1.5 * grid.resolution[0] / m
    assert route(grid, q, sigma, order) == "schwarz"
    auto = fit_grid(grid, v, q, sigma, order)
    direct = fit_grid(grid, v, q, sigma, order, method="sparse")
    assert auto.converged and "Schwarz" in auto.method and auto.stop.startswith("converged")
    assert direct.method.endswith("sparse LU")
    assert _misfit(auto, grid, v) <= 1.005 * _misfit(direct, grid, v)
    assert _misfit(auto, grid, v) >= 0.995 * _misfit(direct, grid, v)


@pytest.mark.parametrize("d", [2, 3])
def test_sample_products_reach_the_optimum_off_the_lattice(d):
    grid, v = _jetsolve_field(d, seed=1)
    h = 3.0 if d == 2 else 3.5
    q = poisson_disk(grid.bounds_min, grid.bounds_max, 0.85 * h, seed=0)
    assert route(grid, q, h, 0) == "sparse"  # small: auto solves directly
    direct = fit_grid(grid, v, q, h, 0)
    free = fit_grid(grid, v, q, h, 0, method="matrix-free", maxiter=3000)
    assert free.converged and "block Jacobi" in free.method
    assert abs(_misfit(free, grid, v) / _misfit(direct, grid, v) - 1.0) <= 0.005


def test_schwarz_needs_far_fewer_iterations_than_block_jacobi():
    grid, v = _jetsolve_field(2, seed=2)
    q = grid_points(grid.bounds_min, grid.bounds_max, counts=[9, 9])
    kw = dict(method="matrix-free", maxiter=3000)
    schwarz = fit_grid(grid, v, q, 4.0, 0, **kw)
    jacobi = fit_grid(grid, v, q, 4.0, 0, preconditioner="block-jacobi", **kw)
    assert "Schwarz" in schwarz.method and "block Jacobi" in jacobi.method
    assert schwarz.converged
    assert schwarz.iterations < 0.5 * jacobi.iterations, (schwarz.iterations, jacobi.iterations)
    if jacobi.converged:
        assert abs(_misfit(schwarz, grid, v) / _misfit(jacobi, grid, v) - 1.0) <= 0.005


def test_the_schwarz_route_is_refused_off_the_lattice():
    grid, v, q, sigma, _ = _smooth_case(3, 0)
    with pytest.raises(ValueError, match="full regular lattice with one sigma and order"):
        fit_grid(grid, v, q[:-1], sigma, 0, method="matrix-free", preconditioner="schwarz")
    sig = np.full(q.shape[0], sigma)
    sig[0] *= 1.1  # one sigma per lattice only
    with pytest.raises(ValueError, match="one sigma and order"):
        fit_grid(grid, v, q, sig, 0, method="matrix-free", preconditioner="schwarz")
    moved = q.copy()
    moved[3, 0] += 0.05
    assert route(grid, moved, sigma, 0, method="matrix-free") == "block-jacobi"
    with pytest.raises(ValueError, match="preconditioner must be one of"):
        fit_grid(grid, v, q, sigma, 0, method="matrix-free", preconditioner="ilu")


@pytest.mark.parametrize("preconditioner", ["schwarz", "block-jacobi"])
def test_warm_start_converges_in_fewer_iterations_to_the_same_answer(preconditioner):
    grid, v, q, sigma, weights = _smooth_case(3, 0)
    kw = dict(
        weights=weights,
        ridge=1e-6,
        method="matrix-free",
        maxiter=3000,
        preconditioner=preconditioner,
        rtol=1e-9,
        misfit_tol=1e-16,
    )
    cold = fit_grid(grid, v, q, sigma, 0, **kw)
    x = grid.points()
    want = cold.field.velocity(x)
    # previous fits: one at the default tolerances, and a converged one of an edited field
    quick = fit_grid(grid, v, q, sigma, 0, **dict(kw, rtol=1e-6, misfit_tol=1e-3))
    edited = fit_grid(
        grid,
        v * (1.0 + 1e-3 * np.sin(3.0 * x[:, :1]).reshape(*v.shape[:-1], 1)),
        q,
        sigma,
        0,
        **kw,
    )
    for previous in (quick, edited):
        warm = fit_grid(grid, v, q, sigma, 0, warm_start=previous.field, **kw)
        assert warm.converged and cold.converged
        # Schwarz converges in tens of iterations from anywhere: a warm start saves a few
        fewer = 0.8 if preconditioner == "block-jacobi" else 0.95
        assert warm.iterations < fewer * cold.iterations, (warm.iterations, cold.iterations)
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
            grid,
            v,
            q,
            sigma,
            0,
            method="matrix-free",
            rtol=1e-12,
            misfit_tol=1e-14,
            maxiter=3000,
            should_stop=stop,
        )
    assert len(calls) == 4


@pytest.mark.parametrize("preconditioner", ["schwarz", "block-jacobi"])
def test_iteration_limit_is_reported(preconditioner):
    grid, v, q, sigma, _ = _smooth_case(2, 1)
    fit = fit_grid(
        grid,
        v,
        q,
        sigma,
        1,
        method="matrix-free",
        rtol=1e-14,
        misfit_tol=1e-14,
        maxiter=3,
        preconditioner=preconditioner,
    )
    assert fit.iterations == 3 and not fit.converged and "maxiter" in fit.method
    assert fit.stop.startswith("not converged: stopped at maxiter 3")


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
