"""Each particle's Jacobian Q, integrated with the motion: Q' = grad u(q_a) Q, Q(0) = I."""

import numpy as np
import pytest
from scipy.linalg import expm

from jetsolve.dynamics.hamiltonian import JetState, rates
from jetsolve.dynamics.simulate import simulate


def _trace_free(m):
    d = m.shape[-1]
    return m - np.trace(m, axis1=-2, axis2=-1)[..., None, None] * np.eye(d) / d


def _state(dim, n=5, seed=1, spread=1.5):
    rng = np.random.default_rng(seed)
    mu = _trace_free(rng.normal(size=(n, dim, dim))) * 0.3
    return JetState(
        rng.uniform(-spread, spread, (n, dim)), rng.normal(size=(n, dim)) * 0.5, mu, sigma=1.0
    )


def _identities(run):
    d = run.q.shape[-1]
    return np.broadcast_to(np.eye(d), run.Q.shape)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_uniform_field_keeps_every_jacobian_the_identity(dim):
    """A lone 0-jet moves rigidly; with a huge sigma its field is uniform around it too."""
    rng = np.random.default_rng(5)
    lone = JetState(np.zeros((1, dim)), rng.normal(size=(1, dim)), np.zeros((1, dim, dim)), 1e6)
    run = simulate(lone, duration=1.0, steps=10)
    assert run.Q.shape == (11, 1, dim, dim)
    assert np.abs(run.Q - _identities(run)).max() < 1e-12
    # a few 0-jets a unit apart under a sigma of 1e4: grad u is at most ~1e-8 everywhere
    crowd = JetState(rng.uniform(-0.5, 0.5, (4, dim)), rng.normal(size=(4, dim)),
                     np.zeros((4, dim, dim)), 1e4)  # fmt: skip
    run = simulate(crowd, duration=1.0, steps=10)
    assert np.abs(run.Q - _identities(run)).max() < 1e-6


@pytest.mark.parametrize("dim", [2, 3])
def test_det_q_stays_one_in_a_divergence_free_flow(dim):
    run = simulate(_state(dim, seed=4, spread=2.0), duration=0.2, steps=40)
    assert np.array_equal(run.Q[0], _identities(run)[0])
    assert np.abs(run.Q - _identities(run)).max() > 1e-3  # the particles did deform
    assert np.abs(np.linalg.det(run.Q) - 1.0).max() < 1e-6


def _normal_mu(dim):
    """Trace-free and normal (mu mu^T = mu^T mu): mu' = 0, so grad u at the particle is fixed."""
    if dim == 2:
        return np.array([[0.3, 0.4], [0.4, -0.3]])  # a symmetric stretch
    stretch = 0.3 * np.diag([1.0, 1.0, -2.0])
    spin = 0.4 * np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    return stretch + spin  # commuting parts: normal


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_a_lone_1_jet_has_q_the_exponential_of_its_own_gradient(dim, backend):
    """A lone 1-jet's grad u at its centre depends on its mu only; Q(t) = expm(t G)."""
    mu = _normal_mu(dim)
    assert np.abs(mu @ mu.T - mu.T @ mu).max() < 1e-15
    state = JetState(np.zeros((1, dim)), np.full((1, dim), 0.2), mu[None], sigma=1.2)
    G = rates(state).grad[0]
    assert np.abs(G).max() > 0.5  # a gradient large enough to show in Q
    run = simulate(state, duration=1.0, steps=200, backend=backend)
    assert np.abs(run.mu - mu).max() < 1e-12  # mu', hence G, stays put
    want = np.stack([expm(t * G) for t in run.t])
    # RK4's error at this dt is well inside this
    assert np.abs(run.Q[:, 0] - want).max() < 1e-9 * np.abs(want).max()


def test_q_moves_by_the_gradient_of_the_interacting_field():
    """dQ/dt, by a central difference of the trajectory, is grad u(q_a) Q_a there."""
    state = _state(3, seed=6, spread=2.0)
    dt = 1e-3
    run = simulate(state, duration=2 * dt, steps=2)
    middle = JetState(run.q[1], run.p[1], run.mu[1], state.sigma)
    want = rates(middle).grad @ run.Q[1]
    central = (run.Q[2] - run.Q[0]) / (2 * dt)
    assert np.abs(central - want).max() < 1e-5 * np.abs(want).max()


def test_blending_leaves_q_to_the_flow():
    """With b = 1 the momenta are the targets after each step; Q still follows grad u."""
    state = _state(2, seed=2, spread=2.0)
    run = simulate(state, duration=0.05, steps=50, blend=1.0)
    k = 25
    dt = run.t[1]
    middle = JetState(run.q[k], run.p[k], run.mu[k], state.sigma)
    want = rates(middle).grad @ run.Q[k]
    central = (run.Q[k + 1] - run.Q[k - 1]) / (2 * dt)
    assert np.abs(want).max() > 0.1
    assert np.abs(central - want).max() < 1e-3 * np.abs(want).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_both_backends_agree_on_q(dim):
    state = _state(dim, n=7, seed=9, spread=1.5)
    numba = simulate(state, duration=0.3, steps=30, backend="numba")
    numpy = simulate(state, duration=0.3, steps=30, backend="numpy")
    deformation = np.abs(numpy.Q - _identities(numpy)).max()
    assert deformation > 1e-2
    assert np.abs(numba.Q - numpy.Q).max() < 1e-10 * deformation
