"""The compiled tracer against the reference on the same field; FastField; the preview's fields.

The physics tests of ``test_streamlines.py`` and ``test_evenly_spaced.py`` run on both tracers;
here the compiled tracer is checked to trace the reference's lines exactly, and its fields
(exact sums, interpolated grids) against the JetField they stand for.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.streamlines import TraceParams, trace_streamlines
from tests.jetsolve.trace.analytic import (
    METHODS,
    SAMPLING,
    assert_same_lines,
    jets,
    params,
    rotation_2d,
    saddle,
    uniform,
)

# -- the compiled tracer traces the reference's lines ----------------------------------------
# Both do the same float operations in the same order (the reference sums as the kernels do),
# so on the same field they take the same decisions and give bitwise the same lines.


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("mode", ["exact", "grid"])
@pytest.mark.parametrize("method", METHODS)
def test_fast_path_traces_the_reference_lines(d, mode, method):
    field = jets(d, 12, seed=d)
    lo, hi = (-2.0,) * d, (2.0,) * d
    fast = FastField.for_field(field, mode, lo, hi)
    seeds = np.random.default_rng(7).uniform(-1.9, 1.9, (25, d))
    trace = TraceParams(
        method=method, step=0.04, max_steps=400, max_length=6.0, bounds_min=lo, bounds_max=hi
    )
    ref = trace_streamlines(fast.__call__, seeds, trace)  # a plain callable: the reference
    got = trace_streamlines(fast, seeds, trace)
    assert_same_lines(ref, got)
    reasons = {line.stop_forward for line in got} | {line.stop_backward for line in got}
    assert len(reasons) >= 2  # the comparison covers more than one kind of stop


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("mode", ["exact", "grid"])
def test_fast_path_traces_the_reference_turn_limited_lines(d, mode):
    field = jets(d, 12, seed=d)
    lo, hi = (-2.0,) * d, (2.0,) * d
    fast = FastField.for_field(field, mode, lo, hi)
    seeds = np.random.default_rng(11).uniform(-1.9, 1.9, (100, d))
    trace = TraceParams(
        step=0.2, max_turn=0.2, max_steps=400, max_length=6.0, bounds_min=lo, bounds_max=hi
    )
    ref = trace_streamlines(fast.__call__, seeds, trace)
    got = trace_streamlines(fast, seeds, trace)
    assert_same_lines(ref, got)
    # the steps were shortened, within bounds (the first and last chords may be cut at the box
    # or a stop)
    chords = np.concatenate(
        [np.linalg.norm(np.diff(line.points, axis=0), axis=1)[1:-1] for line in got]
    )
    assert 0.9 * 0.2 / 16 <= chords.min() < 0.5 * 0.2  # a chord is a little shorter than its step
    assert sum(line.closed for line in got) >= 1


@pytest.mark.parametrize("method", METHODS)
def test_stop_reasons_agree_on_every_kind_of_stop(method):
    # stagnation (saddle), max steps, max length, bounds, loop: on sampled fields
    box = dict(bounds_min=(-1.0, -1.0), bounds_max=(1.0, 1.0))
    sampled_saddle = FastField.sampled(saddle, *SAMPLING[saddle])
    sampled_rotation = FastField.sampled(rotation_2d, *SAMPLING[rotation_2d])
    cases = [
        (sampled_saddle, [[0.0, 0.5]], params(method, step=0.01, max_steps=5000, **box)),
        (sampled_saddle, [[0.0, 0.5]], params(method, step=0.01, min_speed=0.1, **box)),
        (
            FastField.sampled(uniform, *SAMPLING[uniform]),
            [[0.0, 0.0]],
            params(method, step=0.1, max_steps=7),
        ),
        (sampled_rotation, [[1.0, 0.0]], params(method, step=0.07, max_length=0.5)),
        (sampled_rotation, [[1.0, 0.0], [0.4, 0.1]], params(method)),
    ]
    seen = set()
    for field, seeds, trace in cases:
        ref = trace_streamlines(field.__call__, seeds, trace)
        got = trace_streamlines(field, seeds, trace)
        assert_same_lines(ref, got)
        seen |= {line.stop_forward for line in got} | {line.stop_backward for line in got}
    assert seen == {"stagnation", "bounds", "max_steps", "max_length", "loop"}


def test_fast_field_dimension_and_grid_are_checked():
    fast = FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 0.1)
    with pytest.raises(ValueError, match="dimension"):
        trace_streamlines(fast, np.zeros((2, 3)), params())
    with pytest.raises(ValueError, match="cell"):
        FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 0.0)
    with pytest.raises(ValueError, match="bounds"):
        FastField.sampled(uniform, (1.0, -1.0), (-1.0, 1.0), 0.1)
    with pytest.raises(ValueError, match="limit"):
        FastField.sampled(uniform, (-1.0, -1.0), (1.0, 1.0), 1e-4)
    with pytest.raises(ValueError, match="field mode"):
        FastField.for_field(jets(2, 3, 0), "linear", (-1.0, -1.0), (1.0, 1.0))


# -- the compiled fields against the JetField ---------------------------------------------


def test_fast_exact_field_evaluates_the_jet_field():
    for d in (2, 3):
        field = jets(d, 40, seed=11)
        pts = np.random.default_rng(1).uniform(-3, 3, (500, d))
        want = field.velocity(pts)
        np.testing.assert_allclose(
            FastField.exact(field)(pts), want, rtol=0, atol=1e-12 * np.abs(want).max()
        )


def test_fast_grid_of_a_spin_one_jet_still_closes_its_loops():
    # the interpolated field: radius conserved to the grid's accuracy, the loops still close
    field = JetField(
        positions=[[0.0, 0.0]], momenta=[[0.0, 0.0]], mu=[[[0.0, -1.0], [1.0, 0.0]]], sigma=0.5
    )
    fast = FastField.for_field(field, "grid", (-1.5, -1.5), (1.5, 1.5))
    radii = np.array([0.25, 0.5, 0.9])
    seeds = np.stack([radii, np.zeros(3)], axis=1)
    for r0, line in zip(radii, trace_streamlines(fast, seeds, params(step=0.02))):
        assert line.closed
        np.testing.assert_allclose(np.linalg.norm(line.points, axis=1), r0, atol=2e-3)


@pytest.mark.parametrize("d", [2, 3])
def test_grid_velocity_is_within_its_stated_error(d):
    field = jets(d, 30, seed=5)
    grid = FastField.for_field(field, "grid", (-2.0,) * d, (2.0,) * d)
    pts = np.random.default_rng(2).uniform(-2, 2, (3000, d))
    want = field.velocity(pts)
    err = np.abs(grid(pts) - want).max() / np.abs(want).max()
    # the bounds of _compiled_field's notes, for cells of sigma / 6 (2D) and sigma / 3 (3D)
    assert err < {2: 1e-3, 3: 6e-3}[d]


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

    With these seeds: 2D max 1.6e-3, 3D median 5e-3 and 90th percentile 1.7e-2 (sigma = 0.6);
    one 3D line in 40 passes a saddle and leaves on the other side, so 3D is bounded by
    percentiles, not the maximum.
    """
    rng = np.random.default_rng(5)
    field = jets(d, 30, seed=5)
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
    assert_same_lines(ref, got, atol=1e-6)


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
        dopri5 = preview.PreviewSettings(method="dopri5")
        assert preview.trace_params(solution, dopri5).max_turn is None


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
    # fixed steps turn 0.87 rad (exact) and 1.19 (grid); turn-limited ones 0.46, next to the
    # saddles between the vortices
    assert sharpest_visible_turn(lines, step) < 0.5


def test_compiled_steps_use_the_references_constants():
    # numba compiles these in; the compiled modules keep their own copies (see _compiled_steps)
    from jetsolve.trace import _compiled_kernels, _compiled_steps, integrate, steppers

    for name in ("SAFETY", "MIN_FACTOR", "MAX_FACTOR"):
        assert getattr(_compiled_steps, name) == getattr(steppers, name)
    assert _compiled_kernels.CUT_EPS == integrate.CUT_EPS
