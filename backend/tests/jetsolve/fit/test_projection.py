import numpy as np
import pytest

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit import least_squares as fit_module
from jetsolve.fit.least_squares import design_matrix, fit_least_squares
from jetsolve.fit.projection import collocate, project
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.geometry.layouts import grid_points

BOX = ([-1.0, -1.0], [1.0, 1.0])


def _grid_field(func, n=32):
    g = GridSpec((n, n), *BOX)
    x = g.points()
    return GridField(func(x).reshape(n, n, 2), *BOX)


def _vortex_pair():
    src = JetField(
        [[-0.5, 0.0], [0.4, 0.3]],
        np.zeros((2, 2)),
        [[[0, -1], [1, 0]], [[0, 1], [-1, 0]]],
        [0.15, 0.25],
    )
    g = GridSpec((40, 40), *BOX)
    return GridField(sample_velocity(src, g, dtype=float), *BOX)


@pytest.mark.parametrize("order", [0, 1])
def test_collocation_reproduces_samples_at_particles(order):
    data = _grid_field(lambda x: np.stack([np.sin(2 * x[:, 1]), 0.5 * np.cos(x[:, 0])], 1), n=24)
    f = collocate(data, stride=3, sigma=0.25, order=order)
    idx = np.arange(24 * 24).reshape(24, 24)[::3, ::3].ravel()
    x = data.points()[idx]
    assert np.allclose(f.velocity(x), data.values()[idx], atol=1e-9)
    if order == 1:
        g = f.velocity_and_gradient(x).gradient
        want = data.gradient().reshape(-1, 2, 2)[idx]
        want = want - np.trace(want, axis1=1, axis2=2)[:, None, None] / 2 * np.eye(2)
        assert np.allclose(g, want, atol=1e-7 * np.abs(want).max())


@pytest.mark.parametrize("order", [0, 1])
def test_a_jet_field_is_recovered_when_the_layout_matches(order):
    positions = grid_points(*BOX, counts=[5, 5])
    rng = np.random.default_rng(order)
    momenta = rng.normal(size=(25, 2))
    mu = rng.normal(size=(25, 2, 2)) * order
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / 2 * np.eye(2)
    truth = JetField(positions, momenta, mu, 0.4, tol=0.0)
    x = GridSpec((30, 30), *BOX).points()
    got = fit_least_squares(x, truth.velocity(x), positions, 0.4, order, ridge=0.0).field
    # The fit truncates its kernel at FIT_TOL; the conditioning amplifies that a little.
    assert np.allclose(got.momenta, momenta, atol=1e-5)
    assert np.allclose(got.mu, mu, atol=1e-5)


@pytest.mark.parametrize(
    "name, func, max_error",
    [
        ("constant", lambda x: np.tile([1.0, 0.5], (len(x), 1)), 1e-2),
        ("rotation", lambda x: np.stack([-x[:, 1], x[:, 0]], 1), 1e-2),
    ],
)
def test_smooth_fields_reconstruct_at_the_chosen_sigma(name, func, max_error):
    result = project(_grid_field(func), ProjectionOptions(layout="grid", particles=64))
    rep = result.report
    assert rep["relativeL2"] < max_error
    assert rep["divergence"]["outputAnalyticMax"] < 1e-10
    best = min(result.sweep, key=lambda r: r.holdout_error)
    assert best.sigma == pytest.approx(result.sigma)
    assert (
        result.sweep[0].holdout_error > 10 * best.holdout_error
    )  # sigma far below the spacing fails


def test_sweep_error_rises_past_the_best_sigma():
    # the direct route sweeps every ratio (iterative sweeps stop at the first rise)
    result = project(
        _vortex_pair(), ProjectionOptions(layout="grid", particles=100, method="sparse")
    )
    errors = [r.holdout_error for r in result.sweep]
    best = int(np.argmin(errors))
    assert best < len(errors) - 1 and errors[-1] > 2 * errors[best]
    conditions = [r.condition for r in result.sweep]
    assert conditions[-1] > 100 * conditions[0]


def test_adaptive_layout_beats_uniform_grid_at_equal_count():
    data = _vortex_pair()
    grid = project(data, ProjectionOptions(layout="grid", particles=100)).report
    adaptive = project(data, ProjectionOptions(layout="adaptive", particles=100)).report
    assert adaptive["particles"] <= grid["particles"]
    assert adaptive["relativeL2"] < 0.7 * grid["relativeL2"]


def test_particles_beat_downsampling_baseline_on_vortices():
    rep = project(_vortex_pair(), ProjectionOptions(layout="adaptive", particles=100)).report
    assert rep["relativeL2"] < rep["baseline"]["relativeL2"]
    assert rep["baseline"]["floats"] <= 1.5 * rep["bytes"]["particleFloat32"] / 4


def test_source_field_output_is_divergence_free_and_report_says_what_was_removed():
    rep = project(
        _grid_field(lambda x: x.copy()), ProjectionOptions(layout="grid", particles=36, sigma=0.6)
    ).report
    assert rep["divergence"]["inputFdMax"] == pytest.approx(2.0, rel=1e-6)
    assert rep["divergence"]["outputAnalyticMax"] < 1e-10
    assert rep["divergence"]["outputFdMax"] < 0.5
    for key in ("rms", "max", "percentiles", "compressionRatio", "seconds", "bytes"):
        assert key in rep


def test_result_is_a_valid_free_scene():
    from jetsolve.scene.document import parse_scene

    data = _vortex_pair()
    result = project(data, ProjectionOptions(layout="grid", particles=49, order=1))
    scene = parse_scene(result.scene_document(data.grid.bounds_min, data.grid.bounds_max))
    assert all(p.is_free for p in scene.particles) and len(scene.particles) == 49
    assert result.error_slice.shape == (40, 40)


def test_design_matrix_is_sparse_and_refuses_oversize(monkeypatch):
    x = GridSpec((20, 20), *BOX).points()
    q = grid_points(*BOX, counts=[10, 10])
    A, layout = design_matrix(x, q, 0.1, 0)
    assert A.nnz < 0.5 * A.shape[0] * A.shape[1]
    monkeypatch.setattr(fit_module, "MAX_NONZEROS", 1000)
    with pytest.raises(ValueError, match="matrix entries"):
        design_matrix(x, q, 0.1, 0)


@pytest.mark.parametrize(
    "velocity, message",
    [
        (np.full((4, 4, 2), np.nan), "NaN"),
        (np.zeros((0, 4, 2)), "empty"),
        (np.zeros((1, 4, 2)), "at least 2 samples"),
        (np.zeros((4, 4, 3)), "shape"),
    ],
)
def test_bad_grids_are_refused(velocity, message):
    with pytest.raises(ValueError, match=message):
        GridField(velocity, *BOX)


def test_all_zero_field_is_refused():
    with pytest.raises(ValueError, match="zero everywhere"):
        project(GridField(np.zeros((4, 4, 2)), *BOX))


def test_cli_project_writes_scene_and_report(tmp_path, capsys):
    import json

    from jetsolve.cli import main

    data = _vortex_pair()
    field = tmp_path / "field.npz"
    np.savez(
        field,
        velocity=data.velocity.astype(np.float32),
        bounds_min=data.grid.bounds_min,
        bounds_max=data.grid.bounds_max,
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    out, report = tmp_path / "scene.json", tmp_path / "report.json"
    code = main(
        [
            "project",
            str(field),
            "--layout",
            "grid",
            "--particles",
            "49",
            "--sigma",
            "0.3",
            "-o",
            str(out),
            "--report",
            str(report),
        ]
    )
    assert code == 0 and "relative L2 error" in capsys.readouterr().out
    rep = json.loads(report.read_text())
    assert rep["particles"] == 49 and rep["relativeL2"] < 1 and "baseline" in rep
    assert len(json.loads(out.read_text())["particles"]) == 49
    code = main(["project", str(field), "--sigma", "abc", "-o", str(tmp_path / "x.json")])
    assert code == 2 and "--sigma must be a number" in capsys.readouterr().err
    assert not (tmp_path / "x.json").exists()


def test_the_analytic_divergence_check_takes_a_sub_grid_of_large_grids():
    from jetsolve.fit.projection_report import DIVERGENCE_CHECK_SAMPLES, divergence_check_points

    small = _grid_field(lambda x: x.copy(), n=20)
    assert np.array_equal(divergence_check_points(small), small.points())
    box = ([0.0, 0.0, 0.0], [1.0, 2.0, 3.0])
    cube = GridField(np.zeros((64, 64, 64, 3)), *box)
    every = cube.points().reshape(64, 64, 64, 3)
    assert np.array_equal(divergence_check_points(cube), every[::2, ::2, ::2].reshape(-1, 3))
    assert DIVERGENCE_CHECK_SAMPLES == 32**3
    odd = GridField(np.zeros((64, 65, 66, 3)), *box)  # every 2nd would be 32 x 33 x 33: too many
    sub = divergence_check_points(odd)
    every = odd.points().reshape(64, 65, 66, 3)
    assert np.array_equal(sub, every[::3, ::3, ::3].reshape(-1, 3)) and len(sub) == 22**3
