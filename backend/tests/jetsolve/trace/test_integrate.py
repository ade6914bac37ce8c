"""Butcher tableaus, the RK4 / DOPRI5 steppers and the vectorised integration loop."""

import math

import numpy as np
import pytest

from jetsolve.trace.butcher import DOPRI5, RK4, TABLEAUS
from jetsolve.trace.integrate import TraceParams, standard_events, trace_heads
from jetsolve.trace.steppers import dopri5_step, rk4_step, turn_limited_steps
from jetsolve.trace.streamlines import trace_streamlines
from tests.jetsolve.trace.analytic import TRACERS, rotation_2d, saddle, uniform, velocity

# -- Butcher tableaus --------------------------------------------------------


def _conditions(a, b, c):
    """Order conditions (value, exact) for trees of order 1..5, in order."""
    ac = a @ c
    return {
        1: [(b.sum(), 1.0)],
        2: [(b @ c, 1 / 2)],
        3: [(b @ c**2, 1 / 3), (b @ ac, 1 / 6)],
        4: [
            (b @ c**3, 1 / 4),
            (b @ (c * ac), 1 / 8),
            (b @ (a @ c**2), 1 / 12),
            (b @ (a @ ac), 1 / 24),
        ],
        5: [
            (b @ c**4, 1 / 5),
            (b @ (c**2 * ac), 1 / 10),
            (b @ ac**2, 1 / 20),
            (b @ (c * (a @ c**2)), 1 / 15),
            (b @ (c * (a @ ac)), 1 / 30),
            (b @ (a @ c**3), 1 / 20),
            (b @ (a @ (c * ac)), 1 / 40),
            (b @ (a @ (a @ c**2)), 1 / 60),
            (b @ (a @ (a @ ac)), 1 / 120),
        ],
    }


@pytest.mark.parametrize("tab", list(TABLEAUS.values()), ids=list(TABLEAUS))
def test_tableau_structure(tab):
    s = tab.stages
    assert tab.a.shape == (s, s) and tab.c.shape == (s,)
    np.testing.assert_allclose(tab.a.sum(axis=1), tab.c, atol=1e-15)
    np.testing.assert_allclose(tab.b.sum(), 1.0, atol=1e-15)
    assert np.all(np.triu(tab.a) == 0.0), "explicit methods need a strictly lower-triangular a"
    assert not tab.a.flags.writeable


@pytest.mark.parametrize("tab", list(TABLEAUS.values()), ids=list(TABLEAUS))
def test_tableau_order_conditions(tab):
    cond = _conditions(tab.a, tab.b, tab.c)
    for order in range(1, tab.order + 1):
        for value, exact in cond[order]:
            assert value == pytest.approx(exact, abs=1e-14), f"order {order}"


def test_dopri5_embedded_pair():
    np.testing.assert_allclose(DOPRI5.b_low.sum(), 1.0, atol=1e-15)
    np.testing.assert_allclose(DOPRI5.e, DOPRI5.b - DOPRI5.b_low, atol=0)
    low = _conditions(DOPRI5.a, DOPRI5.b_low, DOPRI5.c)
    for order in range(1, 5):
        for value, exact in low[order]:
            assert value == pytest.approx(exact, abs=1e-14)
    # The embedded solution is only of order 4: some order-5 condition fails,
    # which also shows the conditions above can tell orders apart.
    assert max(abs(v - e) for v, e in low[5]) > 1e-4
    # FSAL: the last stage is evaluated at the new point.
    assert DOPRI5.fsal and DOPRI5.c[-1] == 1.0
    np.testing.assert_array_equal(DOPRI5.a[-1], DOPRI5.b)
    assert RK4.b_low is None and not RK4.fsal


# -- steppers ------------------------------------------------------------------


def _circle_end_error(n_steps, method="rk4"):
    """Forward end of an arc of length 2 on the unit circle, vs the exact point."""
    length = 2.0
    params = TraceParams(
        method=method, step=length / n_steps, max_steps=n_steps, max_step=length / n_steps
    )
    (line,) = trace_streamlines(rotation_2d, [[1.0, 0.0]], params)
    assert line.stop_forward == "max_steps"
    exact = np.array([math.cos(length), math.sin(length)])
    return float(np.linalg.norm(line.points[-1] - exact))


def test_rk4_converges_with_order_four():
    e1, e2, e3 = (_circle_end_error(n) for n in (10, 20, 40))
    assert 12.0 < e1 / e2 < 20.0
    assert 12.0 < e2 / e3 < 20.0


def test_rk4_step_accepts_and_keeps_step():
    x = np.array([[1.0, 0.0], [0.0, 2.0]])
    u = rotation_2d(x)
    h = np.array([0.1, 0.3])
    out = rk4_step(rotation_2d, x, u, h, np.array([1.0, -1.0]))
    assert out.accepted.all()
    np.testing.assert_array_equal(out.next_step, h)
    np.testing.assert_allclose(out.velocity, rotation_2d(out.points), atol=0)
    # Unit-speed parametrisation: each head moved h along its circle of radius
    # r, a chord of 2 r sin(h / 2r) (RK4 local error ~ (h/r)^5 / 120).
    r = np.array([1.0, 2.0])
    np.testing.assert_allclose(
        np.linalg.norm(out.points - x, axis=1), 2 * r * np.sin(h / r / 2), rtol=1e-5
    )
    # Backward head turns clockwise.
    assert out.points[1, 0] > 0 and out.points[0, 1] > 0


def test_dopri5_rejects_too_large_steps_and_shrinks_them():
    x = np.array([[1.0, 0.0], [1.0, 0.0]])
    u = rotation_2d(x)
    h = np.array([1e-3, 2.0])
    out = dopri5_step(rotation_2d, x, u, h, np.ones(2), rtol=1e-9, atol=1e-12, max_step=10.0)
    assert out.accepted[0] and not out.accepted[1]
    np.testing.assert_array_equal(out.points[1], x[1])
    assert out.next_step[1] < h[1]
    assert out.next_step[0] > h[0]  # small steps grow


def test_dopri5_error_decreases_with_rtol():
    errors = []
    for rtol in (1e-3, 1e-5, 1e-7, 1e-9):
        params = TraceParams(
            method="dopri5", step=0.1, rtol=rtol, atol=1e-14, max_steps=40, max_step=1.0
        )
        (line,) = trace_streamlines(rotation_2d, [[1.0, 0.0]], params)
        errors.append(float(np.abs(np.linalg.norm(line.points, axis=1) - 1.0).max()))
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-8


def test_dopri5_steps_are_per_seed():
    # Curvature 1/r: the adaptive step grows with the radius.
    params = TraceParams(
        method="dopri5", step=0.01, rtol=1e-6, atol=1e-12, max_steps=30, max_step=10.0
    )
    small, large = trace_streamlines(rotation_2d, [[0.2, 0.0], [3.0, 0.0]], params)
    seg_small = np.median(np.linalg.norm(np.diff(small.points, axis=0), axis=1))
    seg_large = np.median(np.linalg.norm(np.diff(large.points, axis=0), axis=1))
    assert seg_large > 5.0 * seg_small


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_one_field_call_per_stage_for_all_seeds(method):
    calls = []

    def counted_uniform(x):
        calls.append(x.shape[0])
        return np.tile([1.0, 0.0], (x.shape[0], 1))

    params = TraceParams(method=method, step=0.1, bounds_min=(-1, -1), bounds_max=(1, 1))
    trace_streamlines(counted_uniform, [[0.0, 0.0]], params)
    single = len(calls)
    calls.clear()
    seeds = np.stack([np.zeros(9), np.linspace(-0.8, 0.8, 9)], axis=1)
    trace_streamlines(counted_uniform, seeds, params)
    assert len(calls) == single
    assert max(calls) == 2 * 9


def test_trace_heads_rejects_bad_velocity_shape():
    params = TraceParams()
    with pytest.raises(ValueError, match="velocity must return shape"):
        trace_heads(
            lambda x: x[:, :1], np.zeros((2, 2)), [1.0, -1.0], params, standard_events(params, 2)
        )


# -- parameters ------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": "euler"}, "method"),
        ({"step": 0.0}, "step"),
        ({"step": math.nan}, "step"),
        ({"rtol": -1.0}, "rtol"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 2.5}, "max_steps"),
        ({"max_length": 0.0}, "max_length"),
        ({"min_speed": -1.0}, "min_speed"),
        ({"loop_tolerance": 0.0}, "loop_tolerance"),
        ({"max_step": -1.0}, "max_step"),
        ({"max_turn": 0.0}, "max_turn"),
        ({"max_turn": 4.0}, "max_turn"),
        ({"max_turn": math.nan}, "max_turn"),
        ({"max_turn": True}, "max_turn"),
        ({"method": "dopri5", "max_turn": 0.2}, "max_turn applies to method 'rk4' only"),
        ({"bounds_min": (0, 0)}, "bounds_min and bounds_max"),
        ({"bounds_min": (0, 0), "bounds_max": (1, 1, 1)}, "bounds_min and bounds_max"),
        ({"bounds_min": (0, 1), "bounds_max": (1, 1)}, "bounds_min must be < bounds_max"),
    ],
)
def test_trace_params_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TraceParams(**kwargs)


def test_trace_params_defaults_resolve():
    p = TraceParams(step=0.02, bounds_min=[0, 0], bounds_max=[1, 2])
    assert p.resolved_loop_tolerance == 0.02
    assert p.resolved_max_step == pytest.approx(0.2)
    assert p.bounds_max == (1.0, 2.0) and p.dim == 2
    hash(p)  # frozen and hashable (tuples)


# -- turn-limited RK4 ---------------------------------------------------------------


def _vertex_turns(points):
    """The turn at every interior vertex of a polyline (radians)."""
    a, b = np.diff(points, axis=0)[:-1], np.diff(points, axis=0)[1:]
    cos = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.arccos(np.clip(cos, -1.0, 1.0))


@pytest.mark.parametrize("tracer", TRACERS)
def test_turn_limited_steps_draw_a_small_loop_round(tracer):
    # a circle of radius 1.5 steps: fixed steps turn 38-46 degrees per vertex
    seed = [[0.15, 0.0]]
    field = velocity(tracer, rotation_2d)
    (fixed,) = trace_streamlines(field, seed, TraceParams(step=0.1))
    (line,) = trace_streamlines(field, seed, TraceParams(step=0.1, max_turn=0.2))
    assert _vertex_turns(fixed.points).min() > 0.6
    assert line.closed and (line.stop_forward, line.stop_backward) == ("loop", "loop")
    turns = _vertex_turns(line.points)
    assert turns[:-1].max() <= 0.2  # the closing vertex joins chords of the two heads
    assert turns[-1] <= 2 * 0.2
    np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), 0.15, atol=1e-6)
    chords = np.linalg.norm(np.diff(line.points, axis=0), axis=1)
    assert chords.max() <= 3 * chords.min()  # the closing chord within a few steps too


@pytest.mark.parametrize("tracer", TRACERS)
def test_turn_limited_steps_stay_at_the_step_where_the_line_is_straight(tracer):
    params = TraceParams(step=0.05, max_turn=0.2, bounds_min=(-1, -1), bounds_max=(1, 1))
    (line,) = trace_streamlines(velocity(tracer, uniform), [[0.0, 0.0]], params)
    chords = np.linalg.norm(np.diff(line.points, axis=0), axis=1)
    np.testing.assert_allclose(chords[1:-1], 0.05, rtol=1e-12)  # the ends are cut at the box


def test_turn_limited_steps_follow_the_turn_of_the_last_step():
    step, h = 0.1, np.full(4, 0.04)
    u = np.array([[1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    u_new = np.array([[2.0, 0.0], [-1.0, 0.0], [math.cos(0.4), math.sin(0.4)], [math.nan, 0.0]])
    got = turn_limited_steps(u, u_new, h, 0.2, step)
    assert got[0] == pytest.approx(0.08)  # no turn: doubled, at most step
    assert got[1] == pytest.approx(step / 16)  # a reversal: the shortest step
    # twice the limit: about half the step, 0.9 of it (measured as chords: 2 sin(turn / 2))
    assert got[2] == pytest.approx(0.04 * 0.9 * math.sin(0.1) / math.sin(0.2), rel=1e-12)
    assert got[3] == 0.04  # a non-finite velocity keeps the step (the events end the head)
    assert turn_limited_steps(u[:1], u[:1], np.array([0.09]), 0.2, step)[0] == step


@pytest.mark.parametrize("tracer", TRACERS)
def test_turn_limited_steps_close_a_loop_narrower_than_the_shortest_step_once(tracer):
    # radius 0.02 with step 0.1: the steps fall to step / 16 and still turn 0.31 rad each
    (line,) = trace_streamlines(
        velocity(tracer, rotation_2d), [[0.02, 0.0]], TraceParams(step=0.1, max_turn=0.2)
    )
    assert line.closed
    chords = np.linalg.norm(np.diff(line.points, axis=0), axis=1)
    assert chords[:-1].min() == pytest.approx(0.1 / 16, rel=0.01)
    assert line.length == pytest.approx(
        2 * math.pi * 0.02, rel=0.05
    )  # once round, not several times


@pytest.mark.parametrize("tracer", TRACERS)
def test_turn_limited_steps_shorten_at_a_saddle_and_grow_back(tracer):
    # a saddle: the line turns sharply near the stagnation point, then runs straight (fixed steps
    # turn 0.62 there; the curvature rises faster than the steps shrink, so more than max_turn)
    params = TraceParams(
        step=0.1, max_turn=0.2, max_steps=2000, bounds_min=(-2, -2), bounds_max=(2, 2)
    )
    (line,) = trace_streamlines(velocity(tracer, saddle), [[0.005, 1.5]], params)
    assert {line.stop_forward, line.stop_backward} == {"bounds"}
    chords = np.linalg.norm(np.diff(line.points, axis=0), axis=1)[1:-1]
    assert chords.min() >= 0.9 * 0.1 / 16  # a chord is a little shorter than its step
    shortest = int(np.argmin(chords))
    assert chords[shortest] < 0.05 and chords[shortest:].max() == pytest.approx(
        0.1, rel=1e-3
    )  # and grow back
    assert _vertex_turns(line.points).max() < 0.5
