"""The compiled tracer (fast_trace*.py): same lines as the reference, known streamlines, grid accuracy."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.solve.momenta import solve_momenta
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.streamlines import (
    TraceCancelled,
    TraceParams,
    iter_streamline_batches,
    trace_streamlines,
)
from tests.jetsolve.trace.test_streamlines import (
    AXIS,
    METHODS,
    _cross,
    _params,
    rotation_2d,
    rotation_3d,
    uniform,
    vortices,
)


def _jets(d, n, seed, box=2.0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-box, box, (n, d))
    p = rng.normal(size=(n, d))
    mu = rng.normal(size=(n, d, d))
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / d * np.eye(d)
    return JetField(q, p, mu, 0.6)


def _assert_same_lines(ref, fast, atol):
    assert len(ref) == len(fast)
    for a, b in zip(ref, fast):
        assert (a.stop_forward, a.stop_backward, a.closed) == (
            b.stop_forward,
            b.stop_backward,
            b.closed,
        )
        assert a.points.shape == b.points.shape and a.seed_index == b.seed_index
        np.testing.assert_allclose(b.points, a.points, rtol=0, atol=atol)
        np.testing.assert_allclose(
            b.speeds, a.speeds, rtol=0, atol=atol * max(1.0, float(a.speeds.max()))
        )


# -- fast path against the reference on the same field ---------------------------------


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("mode", ["exact", "grid"])
@pytest.mark.parametrize("method", METHODS)
def test_fast_path_traces_the_reference_lines(d, mode, method):
    field = _jets(d, 12, seed=d)
    lo, hi = (-2.0,) * d, (2.0,) * d
    fast = FastField.for_field(field, mode, lo, hi)
    seeds = np.random.default_rng(7).uniform(-1.9, 1.9, (25, d))
    params = TraceParams(
        method=method, step=0.04, max_steps=400, max_length=6.0, bounds_min=lo, bounds_max=hi
    )
    ref = trace_streamlines(fast.__call__, seeds, params)  # a plain callable: the reference tracer
    got = trace_streamlines(fast, seeds, params)
    # RK4 does the same float operations in the same order; DOPRI5's error sum is ordered differently.
    _assert_same_lines(ref, got, atol=1e-12 if method == "rk4" else 1e-8)
    reasons = {line.stop_forward for line in got} | {line.stop_backward for line in got}
    assert len(reasons) >= 2  # the comparison covers more than one kind of stop


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("mode", ["exact", "grid"])
def test_fast_path_traces_the_reference_turn_limited_lines(d, mode):
    field = _jets(d, 12, seed=d)
    lo, hi = (-2.0,) * d, (2.0,) * d
    fast = FastField.for_field(field, mode, lo, hi)
    seeds = np.random.default_rng(11).uniform(-1.9, 1.9, (100, d))
    params = TraceParams(
        step=0.2, max_turn=0.2, max_steps=400, max_length=6.0, bounds_min=lo, bounds_max=hi
    )
    ref = trace_streamlines(fast.__call__, seeds, params)
    got = trace_streamlines(fast, seeds, params)
    _assert_same_lines(ref, got, atol=1e-12)
    # the steps were shortened, within bounds (the first and last chords may be cut at the box or a stop)
    chords = np.concatenate(
        [np.linalg.norm(np.diff(line.points, axis=0), axis=1)[1:-1] for line in got]
    )
    assert 0.9 * 0.2 / 16 <= chords.min() < 0.5 * 0.2  # a chord is a little shorter than its step
    assert sum(line.closed for line in got) >= 1


def test_fast_exact_field_evaluates_the_jet_field():
    for d in (2, 3):
        field = _jets(d, 40, seed=11)
        pts = np.random.default_rng(1).uniform(-3, 3, (500, d))
        want = field.velocity(pts)
        np.testing.assert_allclose(
            FastField.exact(field)(pts), want, rtol=0, atol=1e-12 * np.abs(want).max()
        )


def test_stop_reasons_agree_on_every_kind_of_stop():
    # stagnation (saddle), max steps, max length, bounds, loop: fast against reference on a sampled field
    def saddle(x):
        return np.stack([x[:, 0], -x[:, 1]], axis=1)

    box = dict(bounds_min=(-1.0, -1.0), bounds_max=(1.0, 1.0))
    sampled = FastField.sampled(saddle, (-2.0, -2.0), (2.0, 2.0), 0.05)
    cases = [
        (sampled, [[0.0, 0.5]], _params(step=0.01, max_steps=5000, **box)),
        (sampled, [[0.0, 0.5]], _params(step=0.01, min_speed=0.1, **box)),
        (
            FastField.sampled(uniform, (-2.0, -2.0), (2.0, 2.0), 0.1),
            [[0.0, 0.0]],
            _params(step=0.1, max_steps=7),
        ),
        (
            FastField.sampled(rotation_2d, (-3.0, -3.0), (3.0, 3.0), 0.1),
            [[1.0, 0.0]],
            _params(step=0.07, max_length=0.5),
        ),
        (
            FastField.sampled(rotation_2d, (-3.0, -3.0), (3.0, 3.0), 0.1),
            [[1.0, 0.0], [0.4, 0.1]],
            _params(),
        ),
    ]
    seen = set()
    for field, seeds, params in cases:
        ref = trace_streamlines(field.__call__, seeds, params)
        got = trace_streamlines(field, seeds, params)
        _assert_same_lines(ref, got, atol=1e-12)
        seen |= {line.stop_forward for line in got} | {line.stop_backward for line in got}
    assert seen == {"stagnation", "bounds", "max_steps", "max_length", "loop"}


def test_seed_outside_the_box_and_zero_field_stop_at_once():
    box = dict(bounds_min=(-1, -1), bounds_max=(1, 1))
    (line,) = trace_streamlines(
        FastField.sampled(uniform, (-4, -4), (4, 4), 0.5), [[3.0, 0.0]], _params(**box)
    )
    assert line.points.shape == (1, 2) and (line.stop_forward, line.stop_backward) == (
        "bounds",
        "bounds",
    )
    zero = FastField.exact(JetField(np.zeros((0, 2)), np.zeros((0, 2))))
    (line,) = trace_streamlines(zero, [[0.2, 0.1]], _params())
    assert (line.stop_forward, line.stop_backward) == ("stagnation", "stagnation")
    np.testing.assert_array_equal(line.points, [[0.2, 0.1]])


# -- known streamlines on the fast path ----------------------------------------------


def test_fast_spin_one_jet_gives_closed_loops_around_it():
    field = JetField(
        positions=[[0.0, 0.0]], momenta=[[0.0, 0.0]], mu=[[[0.0, -1.0], [1.0, 0.0]]], sigma=0.5
    )
    radii = np.array([0.1, 0.25, 0.5, 0.9])
    angles = np.array([0.0, 1.0, 2.0, 3.0])
    seeds = radii[:, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    fast = FastField.exact(field)
    for method in METHODS:
        lines = trace_streamlines(fast, seeds, _params(method, step=0.02, max_step=0.05))
        for r0, line in zip(radii, lines):
            assert line.closed and (line.stop_forward, line.stop_backward) == ("loop", "loop")
            np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), r0, atol=1e-6)
            assert line.length == pytest.approx(2 * math.pi * r0, abs=0.05)
        for line in lines[:3]:
            assert np.all(_cross(line.points[:-1], np.diff(line.points, axis=0)) > 0)


def test_fast_grid_of_a_spin_one_jet_still_closes_its_loops():
    # the interpolated field: radius conserved to the grid's accuracy, the loops still close
    field = JetField(
        positions=[[0.0, 0.0]], momenta=[[0.0, 0.0]], mu=[[[0.0, -1.0], [1.0, 0.0]]], sigma=0.5
    )
    fast = FastField.for_field(field, "grid", (-1.5, -1.5), (1.5, 1.5))
    radii = np.array([0.25, 0.5, 0.9])
    seeds = np.stack([radii, np.zeros(3)], axis=1)
    for r0, line in zip(radii, trace_streamlines(fast, seeds, _params(step=0.02))):
        assert line.closed
        np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), r0, atol=2e-3)


@pytest.mark.parametrize("method", METHODS)
def test_fast_rotation_about_an_axis_gives_circles_in_3d(method):
    rng = np.random.default_rng(3)
    seeds = rng.uniform(-1, 1, (6, 3))
    # a linear field: the cubic spline reproduces it exactly far from the grid's edge
    fast = FastField.sampled(rotation_3d, (-4.0,) * 3, (4.0,) * 3, 0.25)
    lines = trace_streamlines(fast, seeds, _params(method))
    for seed, line in zip(seeds, lines):
        assert line.closed
        along = line.points @ AXIS
        radial = np.linalg.norm(line.points - along[:, None] * AXIS, axis=1)
        r0 = np.linalg.norm(seed - (seed @ AXIS) * AXIS)
        np.testing.assert_allclose(along, seed @ AXIS, atol=1e-8)
        np.testing.assert_allclose(radial, r0, atol=1e-6)


def test_fast_uniform_flow_from_a_grid_of_zero_jets_gives_near_straight_lines():
    g = np.arange(-1.0, 1.0001, 0.25)
    q = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    solved = solve_momenta(q, 0.25, np.tile([1.0, 0.0], (q.shape[0], 1)))
    fast = FastField.exact(JetField(q, solved.momenta, sigma=0.25))
    seeds = np.stack([np.zeros(5), np.linspace(-0.4, 0.4, 5)], axis=1)
    params = TraceParams(step=0.02, bounds_min=(-0.5, -0.5), bounds_max=(0.5, 0.5))
    for seed, line in zip(seeds, trace_streamlines(fast, seeds, params)):
        assert (line.stop_forward, line.stop_backward) == ("bounds", "bounds")
        assert line.points[0, 0] == -0.5 and line.points[-1, 0] == 0.5
        assert np.abs(line.points[:, 1] - seed[1]).max() < 5e-3
        assert line.length == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_fast_uniform_field_gives_straight_lines_clipped_to_the_box(method):
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 0.5])
    seeds = np.array([[0.0, 0.0], [0.9, -0.9], [-0.99, 0.49]])
    fast = FastField.sampled(uniform, (-2.0, -2.0), (2.0, 2.0), 0.1)
    lines = trace_streamlines(fast, seeds, _params(method, bounds_min=lo, bounds_max=hi))
    direction = np.array([1.0, 0.5]) / math.hypot(1.0, 0.5)
    for seed, line in zip(seeds, lines):
        assert (line.stop_forward, line.stop_backward) == ("bounds", "bounds")
        rel = line.points - seed
        np.testing.assert_allclose(
            rel[:, 0] * direction[1] - rel[:, 1] * direction[0], 0.0, atol=1e-12
        )
        for end in (line.points[0], line.points[-1]):
            assert np.all(end >= lo) and np.all(end <= hi)
            assert (
                np.isclose(end, lo, rtol=0, atol=1e-12) | np.isclose(end, hi, rtol=0, atol=1e-12)
            ).any()
        np.testing.assert_allclose(line.speeds, math.hypot(1.0, 0.5), rtol=1e-12)


# -- batches and cancellation -------------------------------------------------------


def test_fast_batches_match_a_single_trace_and_stop_when_asked():
    fast = FastField.sampled(vortices, (-1.3, -1.3), (1.3, 1.3), 0.02)
    seeds = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    params = _params(bounds_min=(-1, -1), bounds_max=(1, 1), max_steps=200)
    whole = trace_streamlines(fast, seeds, params)
    batches = list(iter_streamline_batches(fast, seeds, params, batch_size=4))
    assert [len(b) for b in batches] == [4, 4, 2]
    for a, b in zip(whole, [line for batch in batches for line in batch]):
        np.testing.assert_array_equal(a.points, b.points)
    stop = [False]
    got = []
    for batch in iter_streamline_batches(
        fast, seeds, params, batch_size=3, should_stop=lambda: stop[0]
    ):
        got.append(batch)
        stop[0] = True
    assert [len(b) for b in got] == [3]
    with pytest.raises(TraceCancelled):
        trace_streamlines(fast, [[0.5, 0.0]], params, should_stop=lambda: True)


def test_fast_field_dimension_and_grid_are_checked():
    fast = FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 0.1)
    with pytest.raises(ValueError, match="dimension"):
        trace_streamlines(fast, np.zeros((2, 3)), _params())
    with pytest.raises(ValueError, match="cell"):
        FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 0.0)
    with pytest.raises(ValueError, match="bounds"):
        FastField.sampled(uniform, (1.0, -1.0), (-1.0, 1.0), 0.1)
    with pytest.raises(ValueError, match="limit"):
        FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 1e-4)
    with pytest.raises(ValueError, match="field mode"):
        FastField.for_field(_jets(2, 3, 0), "linear", (-1.0, -1.0), (1.0, 1.0))


# -- the interpolated grid against the exact field ----------------------------------------


@pytest.mark.parametrize("d", [2, 3])
def test_grid_velocity_is_within_its_stated_error(d):
    field = _jets(d, 30, seed=5)
    grid = FastField.for_field(field, "grid", (-2.0,) * d, (2.0,) * d)
    pts = np.random.default_rng(2).uniform(-2, 2, (3000, d))
    want = field.velocity(pts)
    err = np.abs(grid(pts) - want).max() / np.abs(want).max()
    assert (
        err < {2: 1e-3, 3: 6e-3}[d]
    )  # module notes: ~2.6e-4 (sigma/6) and ~3e-3 (sigma/3) measured


@pytest.mark.parametrize("shape", [(43, 43, 43), (67, 67), (2, 3, 5), (5, 2), (7, 1, 4)])
def test_compiled_prefilter_gives_scipys_spline_coefficients(shape):
    from scipy import ndimage

    from jetsolve.trace._compiled_field import bspline_prefilter

    d = len(shape)
    values = np.random.default_rng(3).normal(size=shape + (d,))
    want = np.stack(
        [
            ndimage.spline_filter(values[..., c], order=3, output=np.float64, mode="mirror")
            for c in range(d)
        ],
        axis=-1,
    )
    v = np.zeros(shape + (1,) * (3 - d) + (3,))
    v[..., :d] = values.reshape(v.shape[:3] + (d,))
    bspline_prefilter(v)
    np.testing.assert_allclose(
        v[..., :d].reshape(want.shape), want, rtol=0, atol=1e-12 * np.abs(want).max()
    )
    assert not v[..., d:].any()


@pytest.mark.parametrize("d", [2, 3])
def test_grid_lines_stay_close_to_exact_lines(d):
    """Lines of 5 sigma through 40 seeds: vertex by vertex from the seed, grid against exact.

    Measured (this seed): 2D max 1.6e-3, 3D median 5e-3 and 90th percentile 1.7e-2 (sigma = 0.6);
    one 3D line in 40 passes a saddle and leaves on the other side, so 3D is bounded by
    percentiles, not the maximum.
    """
    rng = np.random.default_rng(5)
    field = _jets(d, 30, seed=5)
    lo, hi = (-2.0,) * d, (2.0,) * d
    exact = FastField.exact(field)
    grid = FastField.for_field(field, "grid", lo, hi)
    seeds = rng.uniform(-1.8, 1.8, (40, d))
    params = TraceParams(step=0.05, max_length=3.0, max_steps=1000, bounds_min=lo, bounds_max=hi)
    a = trace_streamlines(exact, seeds, params)
    b = trace_streamlines(grid, seeds, params)
    same = np.mean(
        [
            (x.stop_forward, x.stop_backward) == (y.stop_forward, y.stop_backward)
            for x, y in zip(a, b)
        ]
    )
    dev = []
    for x, y in zip(a, b):
        parts = []
        for px, py in (
            (x.points[x.seed_index :], y.points[y.seed_index :]),
            (x.points[: x.seed_index + 1][::-1], y.points[: y.seed_index + 1][::-1]),
        ):
            m = min(len(px), len(py))
            parts.append(np.abs(px[:m] - py[:m]).max())
        dev.append(max(parts))
    dev = np.array(dev)
    assert same >= 0.9
    if d == 2:
        assert dev.max() < 5e-3
    else:
        assert np.median(dev) < 0.02 and np.percentile(dev, 90) < 0.06


# -- the preview's field modes ----------------------------------------------------------


def _scene_3d(n=12):
    rng = np.random.default_rng(8)
    particles = []
    for _ in range(n):
        mu = rng.normal(size=(3, 3))
        mu -= np.trace(mu) / 3 * np.eye(3)
        particles.append(
            {
                "position": rng.uniform(-1.5, 1.5, 3).tolist(),
                "sigma": 0.6,
                "order": 1,
                "momentum": rng.normal(size=3).tolist(),
                "mu": mu.tolist(),
            }
        )
    return {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-2, -2, -2], "max": [2, 2, 2]},
        "particles": particles,
        "elements": [],
    }


def test_preview_exact_mode_traces_the_reference_lines():
    from jetsolve.trace.scene_lines import streamlines_for_scene

    ref = streamlines_for_scene(_scene_3d(), max_lines=40, field="reference").lines
    got = streamlines_for_scene(_scene_3d(), max_lines=40, field="exact").lines
    # the same RK4 on sums that agree to rounding (cell list against JetField): rounding only
    _assert_same_lines(ref, got, atol=1e-6)


def test_preview_grid_mode_and_field_validation():
    from jetsolve.trace.scene_lines import PreviewSettings, streamlines_for_scene

    exact = streamlines_for_scene(_scene_3d(), max_lines=40, field="exact").lines
    grid = streamlines_for_scene(_scene_3d(), max_lines=40, field="grid").lines
    assert len(grid) == len(exact)
    starts = np.array([line.seed for line in grid])
    np.testing.assert_array_equal(starts, [line.seed for line in exact])
    with pytest.raises(ValueError, match="field must be one of"):
        PreviewSettings(field="linear")


def test_a_grid_too_fine_for_the_box_falls_back_to_the_exact_field():
    from jetsolve.trace._compiled_field import AUTO_GRID_NODES

    field = JetField(
        [[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], sigma=0.05
    )  # cell 0.0167 over a box of 4
    fast = FastField.for_field(field, "grid", (-2.0,) * 3, (2.0,) * 3)
    assert fast.mode == "exact" and AUTO_GRID_NODES[3] < (4 / (0.05 / 3)) ** 3
    assert FastField.for_field(field, "grid", (-0.2,) * 3, (0.2,) * 3).mode == "grid"


VORTEX_PAIR_2D = Path(__file__).resolve().parents[4] / "examples" / "vortex-pair-2d.json"


def test_preview_limits_the_turn_of_rk4_steps_only():
    import jetsolve.trace.scene_lines as preview

    for doc, want in (
        (json.loads(VORTEX_PAIR_2D.read_text()), preview.MAX_TURN),
        (_scene_3d(), preview.MAX_TURN_3D),
    ):
        solution = preview.solve_scene(doc)
        assert preview.trace_params(solution, preview.PreviewSettings()).max_turn == want
        assert preview.coarse_params(solution).max_turn == want
        assert (
            preview.trace_params(solution, preview.PreviewSettings(method="dopri5")).max_turn
            is None
        )


@pytest.mark.parametrize("field", ["exact", "grid", "reference"])
def test_preview_lines_turn_smoothly_round_vortex_cores(field):
    import jetsolve.trace.scene_lines as preview

    def sharpest_visible_turn(lines, step):
        # turns between chords of at least step / 4 (smaller ones sit a pixel from a core's centre)
        worst = 0.0
        for line in lines:
            chords = np.diff(line.points, axis=0)
            length = np.linalg.norm(chords, axis=1)
            cos = np.einsum("ij,ij->i", chords[:-1], chords[1:]) / np.maximum(
                length[:-1] * length[1:], 1e-300
            )
            visible = (length[:-1] >= step / 4) & (length[1:] >= step / 4)
            if visible.any():
                worst = max(worst, float(np.arccos(np.clip(cos[visible], -1, 1)).max()))
        return worst

    # two counter-rotating vortices: lines circle cores a step or two wide
    solution = preview.solve_scene(json.loads(VORTEX_PAIR_2D.read_text()))
    settings = preview.PreviewSettings(field=field)
    step = preview.trace_params(solution, settings).step
    lines = [line for batch in preview.iter_scene_batches(solution, settings) for line in batch]
    assert len(lines) > 10
    # fixed steps: 0.87 rad (exact), 1.19 (grid); turn-limited ones 0.46, next to the saddles between the vortices
    assert sharpest_visible_turn(lines, step) < 0.5
