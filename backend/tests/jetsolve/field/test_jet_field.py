"""Properties of the field of jet particles, on both backends: the numpy reference and the
compiled pair sums (``backend="numba"``).  ``test_pair_sums.py`` checks that the two agree."""

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.gaussian import kernel_jet
from tests.jetsolve.configs import CONFIG_IDS, CONFIGS

backends = pytest.mark.parametrize("backend", ["numpy", "numba"])


def _field(cfg, backend, a=None, tol=0.0, mu_trace=0.0):
    q, p, mu, sigma, order = cfg.particles()
    mu = mu + mu_trace * (order == 1)[:, None, None] * np.eye(cfg.dim)
    return JetField(q, p, mu, sigma, a=cfg.a if a is None else a, tol=tol, backend=backend)


def _points(dim, m=40, seed=5):
    return np.random.default_rng(seed).uniform(-2, 2, size=(m, dim))


@backends
@pytest.mark.parametrize("tol", [0.0, 1e-9])
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_divergence_free_for_a_one(cfg, tol, backend):
    """With or without a trace in mu (div u = 0 for any mu), at scattered and clustered points."""
    x = _points(cfg.dim)
    x = np.concatenate([x, x[0] + np.random.default_rng(6).normal(scale=0.05, size=x.shape)])
    for mu_trace in (0.0, 0.5):
        f = _field(cfg, backend, tol=tol, mu_trace=mu_trace)
        g = f.velocity_and_gradient(x).gradient
        div = np.trace(g, axis1=1, axis2=2)
        assert np.abs(div).max() <= 1e-12 * np.abs(g).max()


@backends
@pytest.mark.parametrize("dim", [2, 3])
def test_gaussian_kernel_is_not_divergence_free(dim, backend):
    cfg = next(c for c in CONFIGS if c.dim == dim and c.orders == "mixed")
    f = _field(cfg, backend, a=0.0)
    g = f.velocity_and_gradient(_points(dim)).gradient
    assert np.abs(np.trace(g, axis1=1, axis2=2)).max() > 1e-2 * np.abs(g).max()


@backends
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_gradient_matches_central_differences(cfg, backend):
    f = _field(cfg, backend, a=0.6)  # a blend exercises every term of the kernel
    x = _points(cfg.dim, m=15)
    g = f.velocity_and_gradient(x).gradient
    h = 1e-5 * float(f.sigma.min())
    for l in range(cfg.dim):
        e = np.zeros(cfg.dim)
        e[l] = h
        fd = (f.velocity(x + e) - f.velocity(x - e)) / (2 * h)
        assert np.allclose(fd, g[:, :, l], rtol=0, atol=1e-7 * np.abs(g).max())


@backends
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_contracted_evaluation_matches_full_kernel_tensors(cfg, backend):
    """u_i = K_ij p_j - mu[j][k] d_k K_ij and its gradient, straight from kernel_jet."""
    q, p, mu, sigma, _ = cfg.particles()
    f = JetField(q, p, mu, sigma, a=0.8, tol=0.0, backend=backend)
    x = _points(cfg.dim, m=9)
    u = np.zeros((len(x), cfg.dim))
    g = np.zeros((len(x), cfg.dim, cfg.dim))
    for b in range(len(q)):
        jet = kernel_jet(x - q[b], np.full(len(x), sigma[b]), 0.8)
        u += np.einsum("mij,j->mi", jet.K, p[b]) - np.einsum("jk,mijk->mi", mu[b], jet.dK)
        g += np.einsum("mijl,j->mil", jet.dK, p[b]) - np.einsum("jk,mijkl->mil", mu[b], jet.ddK)
    sample = f.velocity_and_gradient(x)
    assert np.allclose(sample.velocity, u, atol=1e-13 * np.abs(u).max())
    assert np.allclose(sample.gradient, g, atol=1e-13 * np.abs(g).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_at_origin_is_identity(dim):
    jet = kernel_jet(np.zeros((1, dim)), 0.3, 1.0)
    assert np.allclose(jet.K[0], np.eye(dim), atol=0)


@backends
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("sigma", [0.4, 1.3])
def test_lone_one_jet_gradient_relation(dim, sigma, backend):
    rng = np.random.default_rng(dim)
    mu = rng.normal(size=(dim, dim))
    mu -= np.trace(mu) / dim * np.eye(dim)
    f = JetField(np.zeros((1, dim)), np.zeros((1, dim)), mu[None], sigma, backend=backend)
    g = f.velocity_and_gradient(np.zeros((1, dim))).gradient[0]
    s = 1.0 / sigma**2
    expected = s * (4 * mu - mu.T) if dim == 3 else 2 * s * (3 * mu - mu.T)
    assert np.allclose(g, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
    assert not np.allclose(g, -mu, atol=1e-3)  # the thesis's claim grad u(q) = -mu is wrong


@backends
def test_2d_spin_turns_counter_clockwise(backend):
    f = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0.0, -1.0], [1.0, 0.0]]], 0.5, backend=backend)
    u = f.velocity([[0.1, 0.0], [0.0, 0.1], [-0.1, 0.0]])
    assert u[0, 1] > 0 and u[1, 0] < 0 and u[2, 1] < 0
    assert f.vorticity([[0.0, 0.0]])[0] > 0


@backends
def test_transposed_mu_reverses_the_spin_but_keeps_divergence_zero(backend):
    mu = np.array([[0.3, -1.0], [0.6, -0.3]])
    x = np.array([[0.2, 0.1]])
    f, ft = (
        JetField([[0.0, 0.0]], [[0.0, 0.0]], m[None], 0.5, backend=backend) for m in (mu, mu.T)
    )
    assert np.sign(f.vorticity(x)[0]) == -np.sign(ft.vorticity(x)[0])
    assert abs(ft.divergence(x)[0]) < 1e-12


@backends
def test_pure_trace_mu_produces_no_field(backend):
    f = JetField(np.zeros((1, 3)), np.zeros((1, 3)), [np.eye(3) * 2.0], 0.5, backend=backend)
    assert np.abs(f.velocity(_points(3))).max() < 1e-14


@backends
def test_vorticity_3d_is_curl(backend):
    cfg = next(c for c in CONFIGS if c.dim == 3 and c.orders == "1")
    f = _field(cfg, backend)
    x = _points(3, m=5)
    g = f.velocity_and_gradient(x).gradient
    w = f.vorticity(x)
    assert np.allclose(w[:, 0], g[:, 2, 1] - g[:, 1, 2])
    assert np.allclose(w[:, 2], g[:, 1, 0] - g[:, 0, 1])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(positions=[[0, 0, 0, 0]], momenta=[[0, 0, 0, 0]]), "positions"),
        (dict(positions=[[0, 0]], momenta=[[0, 0, 0]]), "momenta"),
        (dict(positions=[[0, 0]], momenta=[[0, 0]], sigma=-1.0), "sigma"),
        (dict(positions=[[0, np.nan]], momenta=[[0, 0]]), "positions"),
        (dict(positions=[[0, 0]], momenta=[[0, 0]], mu=np.zeros((1, 3, 3))), "mu"),
        (dict(positions=[[0, 0]], momenta=[[0, 0]], a=2.0), "a must"),
    ],
)
def test_bad_inputs_name_the_parameter(kwargs, message):
    with pytest.raises(ValueError, match=message):
        JetField(**kwargs)
