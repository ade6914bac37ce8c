"""The solver's routes (dense, banded, sparse LU; numba or numpy assembly) agree, and report
honest numbers."""

import numpy as np
import pytest

from jetsolve.solve.assembly import assemble
from jetsolve.solve.factorised import inverse_norm1_estimate
from jetsolve.solve.momenta import REFINE_BELOW, solve_momenta
from tests.jetsolve.configs import CONFIG_IDS, CONFIGS
from tests.jetsolve.solve.test_momenta import _spread


def _helix(n, spacing=1.0):
    t = np.arange(n) * spacing / np.hypot(4.0, 4.0 / (2 * np.pi))
    return np.stack([4 * np.cos(t), 4 * np.sin(t), 4.0 / (2 * np.pi) * t], 1)


def _targets(n, d, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, d)), rng.normal(size=(n, d, d))


def _rel(got, want):
    return np.abs(got - want).max() / np.abs(want).max()


@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_numba_and_numpy_backends_solve_alike_on_the_dense_route(cfg):
    q, sigma, order, tv, tg = _spread(cfg)
    fast = solve_momenta(q, sigma, tv, order, tg, a=cfg.a, backend="numba")
    ref = solve_momenta(q, sigma, tv, order, tg, a=cfg.a, backend="numpy")
    assert fast.method == ref.method
    assert _rel(fast.momenta, ref.momenta) < 1e-10
    assert np.abs(fast.mu - ref.mu).max() < 1e-10 * max(1.0, np.abs(ref.mu).max())
    assert fast.condition == pytest.approx(ref.condition, rel=1e-6)


@pytest.mark.parametrize(
    "case",
    ["band-3d-ones", "band-3d-mixed", "band-2d", "sparse-varsigma"],
)
def test_numba_and_numpy_backends_solve_alike_on_the_truncated_routes(case):
    n = 160
    if case.startswith("band-3d") or case == "sparse-varsigma":
        q = _helix(n)
    else:
        t = np.arange(n) * 1.0
        q = np.stack([t, 3 * np.sin(t / 6)], 1)
    d = q.shape[1]
    order = np.arange(n) % 2 if case == "band-3d-mixed" else np.ones(n, int)
    sigma = np.linspace(0.8, 1.0, n) if case == "sparse-varsigma" else 1.0
    tv, tg = _targets(n, d, seed=1)
    fast = solve_momenta(q, sigma, tv, order, tg, dense=False, backend="numba")
    ref = solve_momenta(q, sigma, tv, order, tg, dense=False, backend="numpy")
    want = "sparse LU" if case == "sparse-varsigma" else "banded"
    assert fast.method.startswith(want) and ref.method == fast.method
    assert _rel(fast.momenta, ref.momenta) < 1e-9
    assert fast.residual < 1e-10 and ref.residual < 1e-10
    assert fast.condition == pytest.approx(ref.condition, rel=1e-6)


@pytest.mark.parametrize("route", ["dense", "band", "sparse"])
def test_condition_estimate_is_a_close_lower_bound_of_the_exact_one(route):
    n = 150
    q = _helix(n, spacing=0.8)  # condition ~1e4: something to estimate
    sigma = np.linspace(0.9, 1.1, n) if route == "sparse" else np.full(n, 1.0)
    order = np.ones(n, int)
    tv, tg = _targets(n, 3, seed=2)
    res = solve_momenta(q, sigma, tv, order, tg, dense=route == "dense")
    assert res.method.split()[0] == {"dense": "dense", "band": "banded", "sparse": "sparse"}[route]
    matrix = assemble(q, sigma, order, dense=route == "dense")[0]
    exact = np.linalg.cond(matrix if route == "dense" else matrix.toarray(), 1)
    assert exact > 1e3
    assert exact / 3 <= res.condition <= exact * (1 + 1e-8)


def test_inverse_norm_estimate_bounds_the_exact_norm_from_below_within_a_factor_of_three():
    rng = np.random.default_rng(5)
    for k in range(20):
        n = int(rng.integers(5, 60))
        m = rng.normal(size=(n, n)) + (0.0 if k % 2 else 3.0) * np.eye(
            n
        )  # general and diagonally heavy
        inv = np.linalg.inv(m)
        exact = np.abs(inv).sum(axis=0).max()
        est = inverse_norm1_estimate(
            lambda b, m=m: np.linalg.solve(m, b), lambda b, m=m: np.linalg.solve(m.T, b), n
        )
        assert exact / 3 <= est <= exact * (1 + 1e-12)


def test_truncated_solve_is_refined_to_the_field_and_dense_needs_no_more():
    n = 200
    q = _helix(n)
    tv, tg = _targets(n, 3, seed=3)
    order = np.ones(n, int)
    banded = solve_momenta(q, 1.0, tv, order, tg)
    dense = solve_momenta(q, 1.0, tv, order, tg, dense=True)
    assert banded.method.startswith("banded") and dense.method == "dense Cholesky"
    # the truncated matrix alone leaves ~tol; refinement against the field brings it to round-off
    assert banded.residual < 100 * REFINE_BELOW
    assert dense.residual < 100 * REFINE_BELOW
    assert _rel(banded.momenta, dense.momenta) < 1e-11


def test_ridge_regularises_the_band_route_like_the_dense_one():
    n = 200
    q = _helix(n, spacing=0.7)  # poorly conditioned (above 1e5): ridge matters
    tv, tg = _targets(n, 3, seed=4)
    order = np.ones(n, int)
    banded = solve_momenta(q, 1.0, tv, order, tg, ridge=1e-6)
    dense = solve_momenta(q, 1.0, tv, order, tg, ridge=1e-6, dense=True)
    assert banded.method.startswith("banded")
    assert _rel(banded.momenta, dense.momenta) < 1e-6
    plain = solve_momenta(q, 1.0, tv, order, tg)
    assert plain.condition > 1e5
    assert banded.residual > 1e3 * plain.residual  # the ridge trades exactness for smaller momenta
    assert np.abs(banded.momenta).max() < np.abs(plain.momenta).max()


def test_unknown_backend_is_refused_by_name():
    with pytest.raises(ValueError, match="backend"):
        solve_momenta([[0.0, 0.0]], 1.0, [[1.0, 0.0]], backend="fortran")
