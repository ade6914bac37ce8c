"""Streamlines of fields with known streamlines, stop reasons, batches: on both tracers.

Every test that can runs on the numpy reference tracer and on the compiled one
(``analytic.TRACERS``); ``test_compiled.py`` checks that both give the same lines.
"""

import math

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.solve.momenta import solve_momenta
from jetsolve.trace.streamlines import (
    REASONS,
    TraceCancelled,
    TraceParams,
    iter_streamline_batches,
    trace_streamlines,
)
from tests.jetsolve.trace.analytic import (
    AXIS,
    METHODS,
    TRACERS,
    cross,
    jet_velocity,
    params,
    rotation_2d,
    rotation_3d,
    saddle,
    uniform,
    velocity,
    vortices,
    zero,
)

# -- known streamlines ---------------------------------------------------------------


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("method", METHODS)
def test_rigid_rotation_gives_closed_circles(method, tracer):
    radii = np.array([0.3, 1.0, 1.7])
    seeds = np.stack([radii, np.zeros(3)], axis=1)
    lines = trace_streamlines(
        velocity(tracer, rotation_2d),
        seeds,
        params(method, bounds_min=(-2, -2), bounds_max=(2, 2)),
    )
    for r0, line in zip(radii, lines):
        assert line.closed
        assert (line.stop_forward, line.stop_backward) == ("loop", "loop")
        np.testing.assert_array_equal(line.points[0], line.points[-1])
        np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), r0, atol=1e-6)
        np.testing.assert_allclose(line.speeds, np.linalg.norm(line.points, axis=1), rtol=1e-12)
        np.testing.assert_array_equal(line.points[line.seed_index], line.seed)
        # Once around (a closing gap of at most one step), in the flow direction.
        assert line.length == pytest.approx(2 * math.pi * r0, abs=0.1)
        assert np.all(cross(line.points[:-1], np.diff(line.points, axis=0)) > 0)


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("method", METHODS)
def test_rotation_about_an_axis_gives_circles_in_3d(method, tracer):
    rng = np.random.default_rng(3)
    seeds = rng.uniform(-1, 1, (6, 3))
    lines = trace_streamlines(velocity(tracer, rotation_3d), seeds, params(method))
    for seed, line in zip(seeds, lines):
        assert line.closed
        along = line.points @ AXIS
        radial = np.linalg.norm(line.points - along[:, None] * AXIS, axis=1)
        r0 = np.linalg.norm(seed - (seed @ AXIS) * AXIS)
        np.testing.assert_allclose(along, seed @ AXIS, atol=1e-9)
        np.testing.assert_allclose(radial, r0, atol=1e-6)


@pytest.mark.parametrize("tracer", TRACERS)
def test_spin_one_jet_gives_closed_loops_around_it(tracer):
    field = JetField(
        positions=[[0.0, 0.0]], momenta=[[0.0, 0.0]], mu=[[[0.0, -1.0], [1.0, 0.0]]], sigma=0.5
    )
    radii = np.array([0.1, 0.25, 0.5, 0.9])
    angles = np.array([0.0, 1.0, 2.0, 3.0])
    seeds = radii[:, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    for method in METHODS:
        lines = trace_streamlines(
            jet_velocity(tracer, field), seeds, params(method, step=0.02, max_step=0.05)
        )
        for r0, line in zip(radii, lines):
            assert line.closed and (line.stop_forward, line.stop_backward) == ("loop", "loop")
            np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), r0, atol=1e-6)
            assert line.length == pytest.approx(2 * math.pi * r0, abs=0.05)
        # Near the particle the fluid turns counter-clockwise (conventions page).
        for line in lines[:3]:
            assert np.all(cross(line.points[:-1], np.diff(line.points, axis=0)) > 0)


@pytest.mark.parametrize("tracer", TRACERS)
def test_uniform_flow_from_a_grid_of_zero_jets_gives_near_straight_lines(tracer):
    g = np.arange(-1.0, 1.0001, 0.25)
    q = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    solved = solve_momenta(q, 0.25, np.tile([1.0, 0.0], (q.shape[0], 1)))
    field = JetField(q, solved.momenta, sigma=0.25)
    seeds = np.stack([np.zeros(5), np.linspace(-0.4, 0.4, 5)], axis=1)
    box = TraceParams(step=0.02, bounds_min=(-0.5, -0.5), bounds_max=(0.5, 0.5))
    for seed, line in zip(seeds, trace_streamlines(jet_velocity(tracer, field), seeds, box)):
        assert (line.stop_forward, line.stop_backward) == ("bounds", "bounds")
        assert line.points[0, 0] == -0.5 and line.points[-1, 0] == 0.5
        assert np.abs(line.points[:, 1] - seed[1]).max() < 5e-3
        assert line.length == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("method", METHODS)
def test_uniform_field_gives_straight_lines_clipped_to_the_box(method, tracer):
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 0.5])
    seeds = np.array([[0.0, 0.0], [0.9, -0.9], [-0.99, 0.49]])
    lines = trace_streamlines(
        velocity(tracer, uniform), seeds, params(method, bounds_min=lo, bounds_max=hi)
    )
    direction = np.array([1.0, 0.5]) / math.hypot(1.0, 0.5)
    for seed, line in zip(seeds, lines):
        assert (line.stop_forward, line.stop_backward) == ("bounds", "bounds")
        assert not line.closed
        rel = line.points - seed
        np.testing.assert_allclose(
            rel[:, 0] * direction[1] - rel[:, 1] * direction[0], 0.0, atol=1e-12
        )
        np.testing.assert_array_equal(line.points[line.seed_index], seed)
        assert np.all(np.diff(line.points @ direction) > 0)
        for end in (line.points[0], line.points[-1]):
            on_face = np.isclose(end, lo, rtol=0, atol=1e-12) | np.isclose(
                end, hi, rtol=0, atol=1e-12
            )
            assert on_face.any()
            assert np.all(end >= lo) and np.all(end <= hi)
        np.testing.assert_allclose(line.speeds, math.hypot(1.0, 0.5), rtol=1e-12)


@pytest.mark.parametrize("tracer", TRACERS)
def test_seed_outside_the_box_stops_at_once(tracer):
    (line,) = trace_streamlines(
        velocity(tracer, uniform), [[3.0, 0.0]], params(bounds_min=(-1, -1), bounds_max=(1, 1))
    )
    assert line.points.shape == (1, 2)
    assert (line.stop_forward, line.stop_backward) == ("bounds", "bounds")


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("kind", ["function", "no particles"])
def test_zero_field_stagnates_at_the_seed(kind, tracer):
    if kind == "function":
        field = velocity(tracer, zero)
    else:
        field = jet_velocity(tracer, JetField(np.zeros((0, 2)), np.zeros((0, 2))))
    (line,) = trace_streamlines(field, [[0.2, 0.1]], params())
    assert (line.stop_forward, line.stop_backward) == ("stagnation", "stagnation")
    np.testing.assert_array_equal(line.points, [[0.2, 0.1]])
    np.testing.assert_array_equal(line.speeds, [0.0])


# A saddle sampled on a grid is off by rounding at its stagnation point (a line there turns
# aside), so the compiled tracer follows a strain 1-jet, whose sums are exactly 0 across its axes.
STRAIN_JET = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[1.0, 0.0], [0.0, -1.0]]], sigma=2.0)


@pytest.mark.parametrize(
    "tracer, kind", [("reference", "function"), ("reference", "jet"), ("compiled", "jet")]
)
@pytest.mark.parametrize("method", METHODS)
def test_line_into_a_stagnation_point_stops_there(method, tracer, kind):
    field = saddle if kind == "function" else jet_velocity(tracer, STRAIN_JET)
    box = params(method, step=0.01, bounds_min=(-1, -1), bounds_max=(1, 1), max_steps=5000)
    (line,) = trace_streamlines(field, [[0.0, 0.5]], box)
    assert (line.stop_forward, line.stop_backward) == ("stagnation", "bounds")
    # Unit-speed steps reach the stagnation point within a step, never beyond it.
    assert np.abs(line.points[-1, 1]) <= 0.01 and line.points[-1, 1] >= 0.0
    # (the jet's stages round where they cancel, at the stagnation point: within 1e-15 there)
    rounding = 0.0 if kind == "function" else 1e-15
    assert np.all(np.diff(line.points[line.seed_index :, 1]) < rounding)
    # A speed threshold stops it earlier, where |u| = |y| drops below it.
    (slow,) = trace_streamlines(field, [[0.0, 0.5]], params(method, step=0.01, min_speed=0.1))
    assert slow.stop_forward == "stagnation"
    assert slow.speeds[-1] < 0.1 <= slow.speeds[-2]


@pytest.mark.parametrize("method", METHODS)
def test_non_finite_field_stops_the_line_without_nan_vertices(method):
    # The reference tracer only: a sampled grid cannot hold a field that is NaN in places
    # (the spline's coefficients spread a NaN sample over the whole grid).
    def holed(x):  # NaN outside the unit disc
        u = uniform(x)
        u[np.linalg.norm(x, axis=1) > 1.0] = np.nan
        return u

    (line,) = trace_streamlines(holed, [[0.0, 0.0]], params(method, step=0.05))
    assert (line.stop_forward, line.stop_backward) == ("stagnation", "stagnation")
    assert np.all(np.isfinite(line.points)) and np.all(np.isfinite(line.speeds))
    assert np.linalg.norm(line.points, axis=1).max() <= 1.0


@pytest.mark.parametrize("tracer", TRACERS)
def test_max_steps_is_honoured(tracer):
    (line,) = trace_streamlines(
        velocity(tracer, uniform), [[0.0, 0.0]], params(step=0.1, max_steps=7)
    )
    assert (line.stop_forward, line.stop_backward) == ("max_steps", "max_steps")
    assert line.points.shape == (15, 2)
    assert line.seed_index == 7
    assert line.length == pytest.approx(1.4, rel=1e-12)


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("method", METHODS)
def test_max_length_is_honoured_per_direction(method, tracer):
    (line,) = trace_streamlines(
        velocity(tracer, rotation_2d), [[1.0, 0.0]], params(method, step=0.07, max_length=0.5)
    )
    assert (line.stop_forward, line.stop_backward) == ("max_length", "max_length")
    chords = np.linalg.norm(np.diff(line.points, axis=0), axis=1)
    assert chords[line.seed_index :].sum() == pytest.approx(0.5, rel=1e-12)
    assert chords[: line.seed_index].sum() == pytest.approx(0.5, rel=1e-12)
    # The shortened last chord has its speed evaluated at the cut vertex.
    np.testing.assert_allclose(line.speeds, np.linalg.norm(line.points, axis=1), rtol=1e-12)


@pytest.mark.parametrize("tracer", TRACERS)
def test_stop_reasons_come_from_the_enumeration(tracer):
    assert REASONS == ("bounds", "stagnation", "max_steps", "max_length", "loop", "proximity")
    lines = trace_streamlines(
        velocity(tracer, vortices),
        np.random.default_rng(0).uniform(-1, 1, (20, 2)),
        params(bounds_min=(-1, -1), bounds_max=(1, 1), max_steps=100),
    )
    stops = {line.stop_forward for line in lines} | {line.stop_backward for line in lines}
    assert stops <= set(REASONS)


@pytest.mark.parametrize("tracer", TRACERS)
def test_seeds_are_validated(tracer):
    field = velocity(tracer, uniform)
    with pytest.raises(ValueError, match="seeds must have shape"):
        trace_streamlines(field, np.zeros((3, 4)), params())
    with pytest.raises(ValueError, match="dimension"):
        trace_streamlines(field, np.zeros((3, 3)), params(bounds_min=(0, 0), bounds_max=(1, 1)))
    with pytest.raises(ValueError, match="NaN"):
        trace_streamlines(field, [[math.nan, 0.0]], params())
    assert trace_streamlines(field, np.zeros((0, 2)), params()) == []


# -- batches and cancellation ------------------------------------------------------------


@pytest.mark.parametrize("tracer", TRACERS)
def test_batches_match_a_single_trace(tracer):
    field = velocity(tracer, vortices)
    seeds = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    box = params(bounds_min=(-1, -1), bounds_max=(1, 1), max_steps=200)
    whole = trace_streamlines(field, seeds, box)
    batches = list(iter_streamline_batches(field, seeds, box, batch_size=4))
    assert [len(b) for b in batches] == [4, 4, 2]
    for a, b in zip(whole, [line for batch in batches for line in batch]):
        np.testing.assert_array_equal(a.points, b.points)
        assert (a.stop_forward, a.stop_backward) == (b.stop_forward, b.stop_backward)


@pytest.mark.parametrize("tracer", TRACERS)
def test_batches_stop_when_asked(tracer):
    field = velocity(tracer, rotation_2d)
    seeds = np.zeros((10, 2)) + [0.5, 0.0]
    stop = [False]
    batches = []
    for batch in iter_streamline_batches(
        field, seeds, params(), batch_size=3, should_stop=lambda: stop[0]
    ):
        batches.append(batch)
        stop[0] = True  # a newer edit arrived
    assert [len(b) for b in batches] == [3]
    with pytest.raises(ValueError, match="batch_size"):
        iter_streamline_batches(field, seeds, params(), batch_size=0)


@pytest.mark.parametrize("tracer", TRACERS)
def test_trace_is_cancelled_between_chunks(tracer):
    with pytest.raises(TraceCancelled):
        trace_streamlines(
            velocity(tracer, rotation_2d),
            [[1.0, 0.0]],
            params(step=0.001),
            should_stop=lambda: True,
        )
