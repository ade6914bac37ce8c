"""The Hamiltonian dynamics of free jet particles."""

import numpy as np
import pytest

from jetsolve.dynamics.hamiltonian import JetState, energy, rates
from jetsolve.dynamics.simulate import simulate, state_from_field, write_trajectory
from jetsolve.field.jet_field import JetField
from jetsolve.kernel.gaussian import kernel_jet
from jetsolve.kernel.third_derivative import kernel_third


def _trace_free(m):
    d = m.shape[-1]
    return m - np.trace(m, axis1=-2, axis2=-1)[..., None, None] * np.eye(d) / d


def _state(dim, n=5, seed=1, spread=1.5, order=1):
    rng = np.random.default_rng(seed)
    mu = _trace_free(rng.normal(size=(n, dim, dim))) * 0.3 * order
    return JetState(
        rng.uniform(-spread, spread, (n, dim)), rng.normal(size=(n, dim)) * 0.5, mu, sigma=1.0
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_third_derivative_matches_finite_differences(dim):
    rng = np.random.default_rng(0)
    x = rng.normal(size=(6, dim)) * 0.7
    got = kernel_third(x, 0.9, 0.8)
    h = 1e-5
    for m in range(dim):
        step = np.zeros(dim)
        step[m] = h
        fd = (kernel_jet(x + step, 0.9, 0.8).ddK - kernel_jet(x - step, 0.9, 0.8).ddK) / (2 * h)
        assert np.abs(got[..., m] - fd).max() < 1e-7 * np.abs(got).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_velocity_and_gradient_agree_with_the_field(dim):
    state = _state(dim)
    field = JetField(state.q, state.p, state.mu, sigma=state.sigma, tol=0.0)
    u, grad = field.velocity_and_gradient(state.q)
    r = rates(state)
    assert np.allclose(r.dq, u, rtol=0, atol=1e-12 * np.abs(u).max())
    assert np.allclose(r.grad, grad, rtol=0, atol=1e-12 * np.abs(grad).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_rates_are_the_derivatives_of_the_hamiltonian(dim):
    state = _state(dim)
    r = rates(state)
    h = 1e-6
    dq = np.empty_like(state.q)
    dp = np.empty_like(state.p)
    for a in range(state.n):
        for k in range(dim):
            e = np.zeros_like(state.q)
            e[a, k] = h
            plus_q = energy(JetState(state.q + e, state.p, state.mu, state.sigma))
            minus_q = energy(JetState(state.q - e, state.p, state.mu, state.sigma))
            plus_p = energy(JetState(state.q, state.p + e, state.mu, state.sigma))
            minus_p = energy(JetState(state.q, state.p - e, state.mu, state.sigma))
            dp[a, k] = -(plus_q - minus_q) / (2 * h)
            dq[a, k] = (plus_p - minus_p) / (2 * h)
    assert np.abs(r.dp - dp).max() < 1e-6 * np.abs(r.dp).max()
    assert np.abs(r.dq - dq).max() < 1e-6 * np.abs(r.dq).max()


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("order", [0, 1])
def test_a_short_run_conserves_energy_momentum_and_the_invariants_of_mu(dim, order):
    state = _state(dim, seed=4, spread=2.0, order=order)
    run = simulate(state, duration=0.2, steps=40)
    assert run.t.shape == (41,) and run.q.shape == (41, state.n, dim)
    assert run.energy_drift < 1e-6
    total = run.p.sum(axis=1)
    assert np.abs(total - total[0]).max() < 1e-12 * np.abs(state.p).sum()
    traces = np.trace(run.mu, axis1=2, axis2=3)
    assert np.abs(traces).max() < 1e-12
    for power in (2, 3):
        inv = np.trace(np.linalg.matrix_power(run.mu, power), axis1=2, axis2=3)
        assert np.abs(inv - inv[0]).max() < 1e-6 * max(np.abs(inv[0]).max(), 1e-12) + 1e-15
    if order == 0:
        assert np.abs(run.mu).max() == 0.0


def test_the_particles_move_with_the_field():
    """dq/dt, by a central difference of the trajectory, is the field's velocity there."""
    state = _state(3, seed=6, spread=2.0)
    dt = 1e-3
    run = simulate(state, duration=2 * dt, steps=2)
    middle = JetState(run.q[1], run.p[1], run.mu[1], state.sigma)
    field = JetField(middle.q, middle.p, middle.mu, sigma=state.sigma, tol=0.0)
    u = field.velocity(middle.q)
    central = (run.q[2] - run.q[0]) / (2 * dt)  # error O(dt^2): 2.5e-6 of max |u| here
    assert np.abs(central - u).max() < 1e-5 * np.abs(u).max()


def test_full_blend_follows_the_target_momenta_exactly():
    state = _state(2, seed=2, spread=2.0)
    target = np.tile([0.3, -0.2], (state.n, 1))
    run = simulate(state, duration=0.5, steps=10, blend=1.0, target_momenta=target)
    assert np.array_equal(run.p[1:], np.broadcast_to(target, run.p[1:].shape))


def test_particles_closing_in_are_reported():
    q = np.array([[-0.6, 0.0], [0.6, 0.0]])
    p = np.array([[1.0, 0.0], [-1.0, 0.0]])
    run = simulate(JetState(q, p, np.zeros((2, 2, 2)), 1.0), duration=1.0, steps=50)
    assert any("closed in" in w for w in run.warnings)


def test_a_solved_field_becomes_a_state_and_a_trajectory_file(tmp_path):
    state = _state(3)
    field = JetField(state.q, state.p, state.mu, sigma=1.0)
    back = state_from_field(field)
    assert np.array_equal(back.q, state.q) and back.sigma == 1.0
    run = simulate(back, 0.1, 5)
    write_trajectory(tmp_path / "traj.npz", run)
    with np.load(tmp_path / "traj.npz") as z:
        assert z["t"].shape == (6,) and z["q"].shape == (6, 5, 3)
        assert z["mu"].shape == (6, 5, 3, 3) and z["energy"].shape == (6,)
        assert z["sigma"].shape == (5,) and float(z["a"]) == 1.0
        assert z["Q"].shape == (6, 5, 3, 3) and np.array_equal(z["Q"], run.Q)
        assert np.array_equal(z["Q"][0], np.broadcast_to(np.eye(3), (5, 3, 3)))


def test_per_particle_sigma_and_bad_options_are_refused():
    field = JetField(np.zeros((2, 2)) + [[0, 0], [1, 0]], np.ones((2, 2)), sigma=[0.5, 1.0])
    with pytest.raises(ValueError, match="one shared sigma"):
        state_from_field(field)
    state = _state(2)
    with pytest.raises(ValueError, match="blend must be between 0 and 1"):
        simulate(state, 1.0, 10, blend=1.5)
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        simulate(state, 1.0, 0)
