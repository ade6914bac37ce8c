"""Properties of the momentum solve and its matrix, on both assemblies: the numpy reference
and the compiled one (``backend="numba"``).  ``test_solve_paths.py`` checks that they agree."""

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import SL_BASIS, from_sl_coords, to_sl_coords
from jetsolve.solve.assembly import assemble_system
from jetsolve.solve.combined import relative_gradient_targets
from jetsolve.solve.momenta import SolveError, solve_momenta
from tests.jetsolve.configs import CONFIG_IDS, CONFIGS

backends = pytest.mark.parametrize("backend", ["numpy", "numba"])


def _spread(cfg, seed=0):
    """Particles of a config moved apart to spacing ~ sigma, with random targets."""
    q, _, _, sigma, order = cfg.particles(seed)
    n, d = q.shape
    grid = np.stack(np.meshgrid(*[np.arange(3)] * d, indexing="ij"), -1).reshape(-1, d)[:n]
    q = grid * 0.9 + 0.05 * q
    rng = np.random.default_rng(seed + 1)
    return q, sigma, order, rng.normal(size=(n, d)), rng.normal(size=(n, d, d))


@pytest.mark.parametrize("dim", [2, 3])
def test_sl_basis_is_orthonormal_and_trace_free(dim):
    E = SL_BASIS[dim]
    assert E.shape == (dim * dim - 1, dim, dim)
    gram = np.einsum("eij,fij->ef", E, E)
    assert np.allclose(gram, np.eye(dim * dim - 1), atol=1e-15)
    assert np.allclose(np.trace(E, axis1=1, axis2=2), 0, atol=1e-15)
    m = np.random.default_rng(0).normal(size=(dim, dim))
    m -= np.trace(m) / dim * np.eye(dim)
    assert np.allclose(from_sl_coords(to_sl_coords(m), dim), m)


def _dense_matrix(q, sigma, order, backend):
    return assemble_system(q, sigma, order, 1.0, dense=True, backend=backend).matrix


@backends
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("orders", ["0", "1", "mixed"])
def test_shared_sigma_matrix_is_symmetric_positive_definite(dim, orders, backend):
    cfg = next(
        c for c in CONFIGS if c.dim == dim and c.orders == orders and not c.per_particle_sigma
    )
    q, sigma, order, _, _ = _spread(cfg)
    M = _dense_matrix(q, sigma, order, backend)
    assert np.abs(M - M.T).max() <= 1e-14 * np.abs(M).max()
    assert np.linalg.eigvalsh(M).min() > 0


@backends
def test_per_particle_sigma_matrix_is_not_symmetric(backend):
    cfg = next(c for c in CONFIGS if c.dim == 3 and c.per_particle_sigma)
    q, sigma, order, _, _ = _spread(cfg)
    M = _dense_matrix(q, sigma, order, backend)
    assert np.abs(M - M.T).max() > 1e-3


@backends
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_solve_reproduces_targets(cfg, backend):
    q, sigma, order, tv, tg = _spread(cfg)
    res = solve_momenta(q, sigma, tv, order, tg, a=cfg.a, backend=backend)
    f = JetField(q, res.momenta, res.mu, sigma, a=cfg.a, tol=0.0)
    sample = f.velocity_and_gradient(q)
    assert np.allclose(sample.velocity, tv, atol=1e-9 * np.abs(tv).max())
    ones = order == 1
    want = tg[ones] - np.trace(tg[ones], axis1=1, axis2=2)[:, None, None] / cfg.dim * np.eye(
        cfg.dim
    )
    assert np.allclose(
        sample.gradient[ones], want, atol=1e-9 * max(1.0, np.abs(want).max(initial=0))
    )
    assert np.allclose(np.trace(res.mu, axis1=1, axis2=2), 0, atol=1e-12)
    assert np.all(res.mu[~ones] == 0)
    assert res.residual < 1e-9
    assert np.allclose(res.removed_trace[ones], np.trace(tg[ones], axis1=1, axis2=2))


@backends
@pytest.mark.parametrize("dim", [2, 3])
def test_sparse_truncated_solve_matches_dense(dim, backend):
    n = 40
    t = np.linspace(0, 4 * np.pi, n)
    q = np.stack([np.cos(t), np.sin(t), 0.1 * t], 1)[:, :dim] * 2.0
    q[:, 0] += 0.3 * t  # unwind so that spacing stays ~ sigma
    rng = np.random.default_rng(2)
    tv, tg = rng.normal(size=(n, dim)), rng.normal(size=(n, dim, dim))
    order = np.ones(n, int)
    dense = solve_momenta(q, 0.5, tv, order, tg, dense=True, backend=backend)
    sparse = solve_momenta(q, 0.5, tv, order, tg, dense=False, backend=backend)
    assert "truncated kernel" in sparse.method and "dense" in dense.method
    assert np.allclose(sparse.momenta, dense.momenta, atol=1e-6 * np.abs(dense.momenta).max())
    assert sparse.residual < 1e-8


@backends
def test_free_particles_are_solved_around(backend):
    bg = JetField([[2.0, 0.0]], [[0.0, 3.0]], [[[0.0, -1.0], [1.0, 0.0]]], 0.8)
    q = np.array([[0.0, 0.0], [0.8, 0.2]])
    tv = np.array([[1.0, 0.0], [0.0, 0.0]])
    res = solve_momenta(q, 0.6, tv, background=bg, backend=backend)
    total = JetField(
        np.concatenate([q, bg.positions]),
        np.concatenate([res.momenta, bg.momenta]),
        np.concatenate([np.zeros((2, 2, 2)), bg.mu]),
        np.array([0.6, 0.6, 0.8]),
        tol=0.0,
    )
    assert np.allclose(total.velocity(q), tv, atol=1e-10)


def test_trace_is_removed_and_reported():
    tg = np.array([[[1.0, 0.0], [0.0, 1.0]]])  # pure trace: an expansion
    res = solve_momenta([[0.0, 0.0]], 0.5, [[0.0, 0.0]], [1], tg)
    assert res.removed_trace[0] == pytest.approx(2.0)
    assert any("trace" in w for w in res.warnings)
    assert np.allclose(res.mu, 0, atol=1e-14)


def test_coincident_particles_fail_with_reason():
    with pytest.raises(SolveError, match="coincide"):
        solve_momenta([[0.0, 0.0], [0.0, 0.0]], 0.5, [[1.0, 0.0], [0.0, 1.0]])


def test_ill_conditioned_warns_then_fails_and_ridge_rescues():
    def circle(ratio, n=30):
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        r = n * ratio / (2 * np.pi)
        return np.stack([r * np.cos(t), r * np.sin(t)], 1)

    rng = np.random.default_rng(0)
    tv, tg = rng.normal(size=(30, 2)), rng.normal(size=(30, 2, 2))
    tg -= np.trace(tg, axis1=1, axis2=2)[:, None, None] / 2 * np.eye(2)
    ones = np.ones(30, int)
    good = solve_momenta(circle(1.5), 1.0, tv, ones, tg)
    assert good.condition < 1e3 and not good.warnings
    shaky = solve_momenta(circle(0.75), 1.0, tv, ones, tg)
    assert shaky.condition > 1e6 and any("ill-conditioned" in w for w in shaky.warnings)
    with pytest.raises(SolveError, match="ill-conditioned"):
        solve_momenta(circle(0.4), 1.0, tv, ones, tg)
    # Smooth targets (a rigid rotation) are still met closely once ridge tames the system.
    q = circle(0.4)
    spin = np.array([[0.0, -1.0], [1.0, 0.0]])
    smooth_v, smooth_g = q @ spin.T, np.broadcast_to(spin, (30, 2, 2))
    ridged = solve_momenta(q, 1.0, smooth_v, ones, smooth_g, ridge=1e-8)
    assert ridged.condition < 1e12 and ridged.residual < 1e-3
    assert np.abs(ridged.momenta).max() < 1e3


def test_relative_gradient_targets_add_template_on_top():
    q = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    tv = np.array([[1.0, 0.0], [1.0, 0.5], [1.0, 0.0]])
    spin = np.array([[0.0, -1.0], [1.0, 0.0]])
    templates = np.broadcast_to(spin, (3, 2, 2))
    rel = relative_gradient_targets(q, 1.0, tv, templates, [True, True, False])
    base = solve_momenta(q, 1.0, tv)
    grad0 = JetField(q, base.momenta, sigma=1.0, tol=0).velocity_and_gradient(q).gradient
    assert np.allclose(rel[:2], grad0[:2] + spin)
    assert np.allclose(rel[2], spin)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(positions=[[0, 0]], sigma=0.0, target_velocity=[[1, 0]]), "sigma of particle 0"),
        (
            dict(positions=[[0, 0]], sigma=1.0, target_velocity=[[1, np.inf]]),
            "target_velocity of particle 0",
        ),
        (
            dict(positions=[[0, 0]], sigma=1.0, target_velocity=[[1, 0, 0]]),
            "target_velocity must have shape",
        ),
        (dict(positions=[[0, 0]], sigma=1.0, target_velocity=[[1, 0]], order=[2]), "order"),
        (dict(positions=[[0, 0]], sigma=1.0, target_velocity=[[1, 0]], ridge=-1), "ridge"),
    ],
)
def test_bad_inputs_name_the_cause(kwargs, message):
    with pytest.raises(ValueError, match=message):
        solve_momenta(**kwargs)


@backends
def test_banded_cholesky_for_particles_along_a_curve_matches_dense(backend):
    n = 150
    t = np.arange(n) * 0.25
    q = np.stack([4 * np.cos(t), 0.64 * t, 4 * np.sin(t)], 1)  # a helix at spacing ~ sigma
    rng = np.random.default_rng(3)
    tv, tg = rng.normal(size=(n, 3)), rng.normal(size=(n, 3, 3))
    order = np.ones(n, int)
    banded = solve_momenta(q, 1.0, tv, order, tg, dense=False, backend=backend)
    dense = solve_momenta(q, 1.0, tv, order, tg, dense=True, backend=backend)
    assert banded.method.startswith("banded")
    assert np.allclose(banded.momenta, dense.momenta, atol=1e-7 * np.abs(dense.momenta).max())
    assert banded.residual < 1e-10
    assert banded.condition == pytest.approx(dense.condition, rel=0.5)
