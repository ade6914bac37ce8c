"""The compiled dynamics sums against the numpy reference of ``hamiltonian``."""

import numpy as np
import pytest

from jetsolve.dynamics._rates_compiled import compiled_energy, compiled_field, compiled_rates
from jetsolve.dynamics.hamiltonian import JetState, energy, field_at_particles, rates
from jetsolve.dynamics.simulate import simulate

#: Agreement of the two implementations, relative to the largest entry of each rate.
RELATIVE = 1e-12


def _trace_free(m):
    d = m.shape[-1]
    return m - np.trace(m, axis1=-2, axis2=-1)[..., None, None] * np.eye(d) / d


def _state(dim, n=9, seed=3, a=1.0, order=1, sigma=0.8):
    rng = np.random.default_rng(seed)
    mu = _trace_free(rng.normal(size=(n, dim, dim))) * 0.4 * order
    mu[0] += 0.2 * np.eye(dim)  # a trace changes nothing in u, but the sums must carry it
    return JetState(rng.uniform(-1.5, 1.5, (n, dim)), rng.normal(size=(n, dim)), mu, sigma, a)


def _relative(got, want):
    return np.abs(got - want).max() / np.abs(want).max()


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("a", [1.0, 0.35, 0.0])
@pytest.mark.parametrize("order", [0, 1])
def test_rates_agree_with_the_reference(dim, a, order):
    state = _state(dim, a=a, order=order)
    want, got = rates(state), compiled_rates(state)
    for name in ("dq", "dp", "grad"):
        assert _relative(getattr(got, name), getattr(want, name)) < RELATIVE, name
    if order:
        assert _relative(got.dmu, want.dmu) < RELATIVE
    else:
        assert np.abs(got.dmu).max() == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_field_and_energy_agree_with_the_reference(dim):
    state = _state(dim, seed=8)
    u, grad = compiled_field(state)
    ref = field_at_particles(state, hessian=False)
    assert _relative(u, ref.u) < RELATIVE and _relative(grad, ref.grad) < RELATIVE
    assert abs(compiled_energy(state) - energy(state)) < RELATIVE * abs(energy(state))


def test_a_lone_particle_moves_at_its_momentum_with_no_force():
    state = JetState(np.zeros((1, 3)), np.array([[0.3, -0.1, 0.2]]), _state(3, n=1).mu, 1.0)
    r = compiled_rates(state)
    assert np.array_equal(r.dp, np.zeros((1, 3)))
    assert np.allclose(r.dq, state.p, rtol=0, atol=1e-15)


def test_pairs_far_apart_and_coincident_agree():
    """Pairs at 12 sigma (phi underflows toward 1e-63) and two particles on one spot."""
    state = _state(3, n=4, seed=5)
    q = state.q.copy()
    q[1] = q[0] + [12 * state.sigma, 0, 0]
    q[3] = q[2]
    moved = JetState(q, state.p, state.mu, state.sigma)
    want, got = rates(moved), compiled_rates(moved)
    for name in ("dq", "dp", "dmu"):
        assert _relative(getattr(got, name), getattr(want, name)) < RELATIVE, name


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_both_backends_conserve_energy_and_momentum(backend):
    state = _state(3, n=6, seed=4)
    run = simulate(state, duration=0.2, steps=40, backend=backend)
    assert run.energy_drift < 1e-6
    total = run.p.sum(axis=1)
    assert np.abs(total - total[0]).max() < 1e-12 * np.abs(state.p).sum()


def test_runs_of_the_two_backends_agree():
    state = _state(2, n=7, seed=9)
    fast = simulate(state, duration=0.5, steps=25)
    ref = simulate(state, duration=0.5, steps=25, backend="numpy")
    for name in ("q", "p", "mu", "energy"):
        assert _relative(getattr(fast, name), getattr(ref, name)) < 1e-10, name


def test_an_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="backend must be one of"):
        simulate(_state(2), 1.0, 2, backend="fortran")
