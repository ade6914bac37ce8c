"""normal_cg: preconditioned CG on regularised normal equations and its stopping rules."""

import numpy as np
import pytest

from jetsolve.errors import Cancelled
from jetsolve.fit.normal_cg import normal_cg, stop_reason


def _problem(seed=0, m=300, n=40, decay=1e-3):
    """A least-squares problem with singular values from 1 down to ``decay``."""
    rng = np.random.default_rng(seed)
    u, _ = np.linalg.qr(rng.normal(size=(m, n)))
    w, _ = np.linalg.qr(rng.normal(size=(n, n)))
    A = u @ np.diag(np.geomspace(1.0, decay, n)) @ w.T
    v = A @ rng.normal(size=n) + 0.3 * rng.normal(size=m)  # not in the range: a real misfit
    return A, v


def test_the_optimum_is_reached_and_the_misfit_tracked_without_the_samples():
    A, v = _problem()
    N, shift = A.T @ A, 1e-10
    c, trace = normal_cg(lambda p: N @ p, lambda g: g, A.T @ v, shift, float(v @ v))
    best = np.linalg.lstsq(A, v, rcond=None)[0]
    assert trace.converged and trace.reason in ("misfit", "tolerance")
    want = np.linalg.norm(A @ best - v)
    assert np.linalg.norm(A @ c - v) <= (1 + 1e-3) * want
    # the misfit the iteration reports is the real one
    assert trace.misfits[-1] == pytest.approx(np.linalg.norm(A @ c - v), rel=1e-6)
    assert trace.norm_estimate <= np.linalg.norm(A, 2) * (1 + 1e-12)
    assert trace.norm_estimate >= 0.5 * np.linalg.norm(A, 2)
    assert stop_reason(trace, 1e-6, 500).startswith("converged")


def test_tighter_tolerances_reach_the_optimum_to_rounding():
    A, v = _problem(1)
    N = A.T @ A
    c, trace = normal_cg(
        lambda p: N @ p, lambda g: g, A.T @ v, 0.0, float(v @ v), rtol=1e-12, misfit_tol=1e-16
    )
    best = np.linalg.lstsq(A, v, rcond=None)[0]
    assert trace.converged
    assert np.abs(A @ c - A @ best).max() <= 1e-8 * np.abs(A @ best).max()


def test_a_preconditioner_takes_fewer_iterations_to_the_same_answer():
    A, v = _problem(2, decay=1e-4)
    N = A.T @ A
    kw = dict(rtol=1e-10, misfit_tol=1e-14, maxiter=2000)
    plain, t1 = normal_cg(lambda p: N @ p, lambda g: g, A.T @ v, 1e-12, float(v @ v), **kw)
    inverse = np.linalg.inv(N + 1e-12 * np.eye(N.shape[0]))
    exact, t2 = normal_cg(
        lambda p: N @ p, lambda g: inverse @ g, A.T @ v, 1e-12, float(v @ v), **kw
    )
    assert t2.converged and len(t2.alphas) <= 3 < len(t1.alphas)
    assert np.linalg.norm(A @ exact - v) == pytest.approx(np.linalg.norm(A @ plain - v), rel=1e-6)


def test_an_iteration_limit_is_reported_with_the_residual():
    A, v = _problem(3, decay=1e-6)
    N = A.T @ A
    _, trace = normal_cg(
        lambda p: N @ p,
        lambda g: g,
        A.T @ v,
        0.0,
        float(v @ v),
        rtol=1e-14,
        misfit_tol=1e-16,
        maxiter=5,
    )
    assert not trace.converged and trace.reason == "maxiter" and len(trace.alphas) == 5
    text = stop_reason(trace, 1e-14, 5)
    assert text.startswith("not converged: stopped at maxiter 5 with normal residual")


def test_cancellation_between_iterations():
    A, v = _problem(4, decay=1e-6)
    N = A.T @ A
    calls = []

    def stop():
        calls.append(1)
        return len(calls) > 2

    with pytest.raises(Cancelled):
        normal_cg(
            lambda p: N @ p,
            lambda g: g,
            A.T @ v,
            0.0,
            float(v @ v),
            rtol=1e-14,
            misfit_tol=1e-16,
            should_stop=stop,
        )
    assert len(calls) == 3
