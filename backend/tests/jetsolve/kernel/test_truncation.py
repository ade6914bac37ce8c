import numpy as np
import pytest

from jetsolve.field import jet_field as field_module
from jetsolve.field.jet_field import JetField, _pair_terms
from jetsolve.kernel.gaussian import kernel_coefficients
from jetsolve.kernel.truncation import (
    cutoff_ratio,
    gradient_envelope,
    pair_bound,
    particle_mass,
    velocity_envelope,
)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_cutoff_ratio_meets_tolerance_and_is_tight(tol):
    rho = cutoff_ratio(tol)
    assert pair_bound(rho) == pytest.approx(tol, rel=1e-6)
    beyond = np.linspace(rho, rho + 10, 200)
    assert np.all(pair_bound(beyond) <= tol * (1 + 1e-9))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("a", [0.0, 0.5, 1.0])
def test_per_pair_contributions_respect_the_envelopes(dim, a):
    """The stated per-pair bounds hold for random momenta, mu (with trace), directions."""
    rng = np.random.default_rng(dim)
    P = 20000
    sigma = rng.uniform(0.2, 3.0, P)
    rho = rng.uniform(0.0, 8.0, P)
    direction = rng.normal(size=(P, dim))
    x = direction / np.linalg.norm(direction, axis=1, keepdims=True) * (rho * sigma)[:, None]
    p = rng.normal(size=(P, dim))
    mu = rng.normal(size=(P, dim, dim))
    s, ac = kernel_coefficients(sigma, dim, a)
    v, g = _pair_terms(x, p, mu, s, ac, True)
    mass = particle_mass(p, mu, sigma)
    phi = np.exp(-(rho**2))
    assert np.all(np.linalg.norm(v, axis=1) <= phi * velocity_envelope(rho) * mass * (1 + 1e-12))
    assert np.all(
        np.linalg.norm(g, axis=(1, 2)) <= phi * gradient_envelope(rho) * mass / sigma * (1 + 1e-12)
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_truncated_field_within_stated_bound(dim, monkeypatch):
    monkeypatch.setattr(field_module, "DENSE_PAIR_LIMIT", 0)  # force the tree path
    rng = np.random.default_rng(3)
    n = 400 if dim == 2 else 600
    q = rng.uniform(-4, 4, size=(n, dim))
    p = rng.normal(size=(n, dim))
    mu = rng.normal(size=(n, dim, dim))
    sigma = rng.uniform(0.3, 0.8, n)
    x = rng.uniform(-4, 4, size=(300, dim))
    for tol in (1e-4, 1e-9):
        approx = JetField(q, p, mu, sigma, tol=tol).velocity_and_gradient(x)
        exact = JetField(q, p, mu, sigma, tol=0.0).velocity_and_gradient(x)
        mass = particle_mass(p, mu, sigma)
        du = np.linalg.norm(approx.velocity - exact.velocity, axis=1)
        dg = np.linalg.norm(approx.gradient - exact.gradient, axis=(1, 2))
        assert du.max() <= tol * mass.sum()
        assert dg.max() <= tol * (mass / sigma).sum()
        if tol == 1e-4:
            assert du.max() > 0  # the tree path really dropped something
