"""Evenly spaced 2D lines: their properties on both tracers, and the reference against compiled."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jetsolve.trace._compiled_evenly_spaced import evenly_spaced_fast
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.evenly_spaced import (
    OccupancyGrid,
    evenly_spaced_lines,
    first_seeds,
    side_seed_stride,
    side_seeds,
)
from jetsolve.trace.seeding import particle_ring_seeds
from jetsolve.trace.streamlines import (
    TraceCancelled,
    TraceParams,
    evenly_spaced_2d,
    iter_evenly_spaced_2d,
)
from tests.jetsolve.trace.analytic import (
    BOX,
    METHODS,
    SAMPLING,
    TRACERS,
    assert_same_lines,
    min_distance_between_lines,
    rotation_2d,
    saddle,
    uniform,
    velocity,
    vortex_pair,
    vortices,
)

VORTEX_PAIR_2D = Path(__file__).resolve().parents[4] / "examples" / "vortex-pair-2d.json"


def _vertices(lines):
    return np.concatenate([line.points for line in lines])


# -- properties, on both tracers -------------------------------------------------------------


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize("method", METHODS)
def test_evenly_spaced_lines_keep_separation_and_cover_the_box(method, tracer):
    d_sep = 0.1
    params = TraceParams(method=method, step=0.02, max_steps=1000, **BOX)
    lines = evenly_spaced_2d(velocity(tracer, vortices), params, d_sep, d_test_ratio=0.5, seed=4)
    assert len(lines) > 20
    closest, tree = min_distance_between_lines(lines)
    assert closest >= 0.5 * d_sep * (1 - 1e-9)
    g = np.linspace(-1, 1, 81)
    probe = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    dist, _ = tree.query(probe)
    assert np.mean(dist <= d_sep) > 0.97
    assert dist.max() < 2.0 * d_sep
    for line in lines:
        assert line.points.shape[0] >= 2
        assert np.all((line.points >= -1) & (line.points <= 1))
        np.testing.assert_array_equal(line.points[line.seed_index], line.seed)


@pytest.mark.parametrize("tracer", TRACERS)
def test_every_seed_is_d_sep_and_every_vertex_d_test_from_the_lines_before(tracer):
    d_sep, d_test = 0.1, 0.05
    params = TraceParams(step=0.025, max_turn=0.2, **BOX)
    lines = evenly_spaced_2d(velocity(tracer, vortex_pair), params, d_sep, seed=2)
    assert len(lines) > 20
    for k in range(1, len(lines)):
        before = _vertices(lines[:k])
        seed_gap = np.linalg.norm(before - lines[k].seed, axis=1).min()
        vertex_gap = np.linalg.norm(before[:, None] - lines[k].points[None], axis=2).min()
        assert seed_gap >= d_sep * (1 - 1e-12) and vertex_gap >= d_test * (1 - 1e-12)


@pytest.mark.parametrize("tracer", TRACERS)
def test_evenly_spaced_lines_of_a_rotation_are_concentric_loops(tracer):
    d_sep = 0.12
    params = TraceParams(step=0.03, **BOX)
    lines = evenly_spaced_2d(velocity(tracer, rotation_2d), params, d_sep)
    inner = [line for line in lines if np.linalg.norm(line.points, axis=1).max() < 0.95]
    assert len(inner) >= 5
    for line in inner:
        r = np.linalg.norm(line.points, axis=1)
        assert line.closed
        # RK4 drift, worse on tiny loops
        assert np.ptp(r) < 1e-6 + 1e-3 * (params.step / r.max()) ** 4
    radii = np.sort([np.linalg.norm(line.seed) for line in inner])
    assert np.all(np.diff(radii) >= 0.5 * d_sep - 1e-9)


@pytest.mark.parametrize("tracer", TRACERS)
def test_evenly_spaced_lines_are_deterministic(tracer):
    field = velocity(tracer, vortices)
    params = TraceParams(step=0.025, **BOX)
    a = evenly_spaced_2d(field, params, 0.12, seed=7)
    b = evenly_spaced_2d(field, params, 0.12, seed=np.random.default_rng(7))
    c = evenly_spaced_2d(field, params, 0.12, seed=8)
    assert_same_lines(a, b)
    assert len(a) != len(c) or any(not np.array_equal(la.points, lc.points) for la, lc in zip(a, c))


@pytest.mark.parametrize("tracer", TRACERS)
def test_evenly_spaced_initial_seeds_and_max_lines(tracer):
    params = TraceParams(step=0.025, **BOX)
    first = np.array([[0.3, 0.2], [-0.6, 0.1]])
    field = velocity(tracer, vortices)
    lines = evenly_spaced_2d(field, params, 0.1, initial_seeds=first, max_lines=7)
    assert len(lines) == 7
    np.testing.assert_array_equal(lines[0].seed, first[0])
    np.testing.assert_array_equal(lines[1].seed, first[1])


@pytest.mark.parametrize("tracer", TRACERS)
def test_evenly_spaced_batches_and_cancellation(tracer):
    field = velocity(tracer, vortices)
    params = TraceParams(step=0.01, **BOX)
    batches = []
    stop = [False]
    for batch in iter_evenly_spaced_2d(
        field, params, 0.05, max_lines=300, should_stop=lambda: stop[0]
    ):
        batches.append(batch)
        stop[0] = len(batches) == 2  # a newer edit arrived after the second batch
    assert len(batches) == 2 and all(batches)
    assert len(list(iter_evenly_spaced_2d(field, params, 0.1, should_stop=lambda: True))) == 0
    with pytest.raises(TraceCancelled):
        evenly_spaced_2d(field, params, 0.1, should_stop=lambda: True)


@pytest.mark.parametrize("tracer", TRACERS)
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(params=TraceParams(step=0.01)), "2D bounds"),
        (dict(d_sep=0.0), "d_sep"),
        (dict(d_test_ratio=1.5), "d_test_ratio"),
        (dict(params=TraceParams(step=0.2, **BOX)), "params.step"),
        (dict(max_lines=0), "max_lines"),
        (dict(initial_seeds=np.zeros((2, 3))), "initial_seeds"),
        (dict(seed="x"), "seed"),
    ],
)
def test_evenly_spaced_validation(kwargs, match, tracer):
    field = velocity(tracer, vortices)
    args = dict(velocity=field, params=TraceParams(step=0.01, **BOX), d_sep=0.1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        evenly_spaced_2d(**args)
    with pytest.raises(ValueError, match=match):
        iter_evenly_spaced_2d(**args)  # checked at the call, not at the first batch


# -- the reference runs the compiled tracer's algorithm ----------------------------------------


@pytest.mark.parametrize(
    "fn, stops",
    [
        (vortex_pair, {"bounds", "proximity", "loop"}),
        (uniform, {"bounds"}),  # parallel lines never meet
        (saddle, {"bounds", "proximity"}),
    ],
    ids=["vortex_pair", "uniform", "saddle"],
)
@pytest.mark.parametrize(
    "kind",
    [dict(method="rk4"), dict(method="dopri5"), dict(method="rk4", max_turn=0.2)],
    ids=["rk4", "dopri5", "turn-limited"],
)
def test_reference_and_compiled_give_the_same_lines(fn, stops, kind):
    fast = FastField.sampled(fn, *SAMPLING[fn])
    params = TraceParams(step=0.025, max_steps=1000, **BOX, **kind)
    first = np.array([[-0.4, 0.1], [0.4, 0.1], [0.0, 0.0]])
    ref = list(iter_evenly_spaced_2d(fast.__call__, params, 0.1, seed=5, initial_seeds=first))
    got = list(iter_evenly_spaced_2d(fast, params, 0.1, seed=5, initial_seeds=first))
    # the same arithmetic in the same order: the same decisions, bitwise the same vertices
    assert [len(b) for b in ref] == [len(b) for b in got]
    assert_same_lines([x for b in ref for x in b], [x for b in got for x in b])
    seen = {x.stop_forward for b in got for x in b} | {x.stop_backward for b in got for x in b}
    assert seen >= stops


def test_reference_and_compiled_give_the_same_batches():
    fast = FastField.sampled(vortices, *SAMPLING[vortices])
    params = TraceParams(step=0.02, **BOX)
    queue = first_seeds(params, 0.08, 3, np.zeros((0, 2)))
    args = (params, 0.08, 0.04, queue, 30)
    ref = list(evenly_spaced_lines(fast.__call__, *args, batch_lines=8))
    got = list(evenly_spaced_fast(fast, *args, batch_lines=8))
    assert [len(b) for b in got] == [8, 8, 8, 6]  # max_lines = 30
    assert [len(b) for b in ref] == [len(b) for b in got]
    assert_same_lines([x for b in ref for x in b], [x for b in got for x in b])


def test_reference_and_compiled_give_the_editors_lines_of_a_vortex_pair():
    from jetsolve.trace import scene_lines

    solution = scene_lines.solve_scene(json.loads(VORTEX_PAIR_2D.read_text()))
    settings = scene_lines.PreviewSettings(field="grid")
    editor = [x for b in scene_lines.iter_scene_batches(solution, settings) for x in b]
    # the same call as iter_scene_batches: rings of seeds round the particles first
    field, scene = solution.field, solution.scene
    rings = particle_ring_seeds(field.positions, field.sigma, per_ring=4)
    inside = np.all((rings > scene.bounds_min) & (rings < scene.bounds_max), axis=1)
    fast = scene_lines.scene_velocity(solution, "grid")
    args = (
        scene_lines.trace_params(solution, settings),
        float(np.max(scene.bounds_max - scene.bounds_min)) / settings.density,
    )
    kw = dict(seed=settings.seed, max_lines=settings.max_lines, initial_seeds=rings[inside])
    assert len(editor) > 10
    assert_same_lines(editor, evenly_spaced_2d(fast, *args, **kw))
    assert_same_lines(editor, evenly_spaced_2d(fast.__call__, *args, **kw))


# -- the rules both share ---------------------------------------------------------------------


def test_occupancy_grid_finds_what_a_search_of_every_vertex_finds():
    rng = np.random.default_rng(0)
    lo, hi, cell = np.array([-1.0, 0.0]), np.array([1.0, 0.5]), 0.07
    grid = OccupancyGrid(lo, hi, cell)
    vertices = rng.uniform(lo, hi, (300, 2))
    grid.add(vertices)
    assert grid.shape == (29, 8)
    queries = np.concatenate([rng.uniform(lo - 0.2, hi + 0.2, (2000, 2)), vertices[:5] + 1e-3])
    for radius in (cell, 2 * cell, 0.5 * cell):
        want = [bool(np.any(((vertices - q) ** 2).sum(axis=1) < radius * radius)) for q in queries]
        got = [grid.near(float(x), float(y), radius) for x, y in queries]
        assert got == want
        assert 0 < sum(want) < len(want)
    assert not grid.near(math.nan, 0.2, cell)


def test_side_seeds_lie_d_sep_off_every_stride_th_vertex():
    points = np.stack([np.linspace(0.0, 1.0, 11), np.full(11, 0.5)], axis=1)
    seeds = side_seeds(points, 0.2, 3)
    np.testing.assert_allclose(
        seeds,
        [[x, y] for x in (0.0, 0.3, 0.6, 0.9) for y in (0.7, 0.3)],
        rtol=0,
        atol=1e-15,
    )
    back = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])  # turns back: no tangent at [1, 0]
    np.testing.assert_array_equal(
        side_seeds(back, 0.5, 1), [[0.0, 0.5], [0.0, -0.5], [0.0, -0.5], [0.0, 0.5]]
    )
    assert side_seed_stride(0.1, 0.02) == 2  # d_sep / 2 = 2.5 steps, rounded down
    assert side_seed_stride(0.1, 0.06) == 1
