"""Projection at a moderate 3D size through the matrix-free fit: error against the baseline,
warm starts."""

import numpy as np
import pytest

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.baselines import raw_bytes
from jetsolve.fit.projection import project
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.fit.ratio_fit import guessed_model, lattice_for_bytes
from jetsolve.fit.sigma_sweep import sweep_crop

N = 24
BOX = (np.zeros(3), np.full(3, float(N)))  # one world unit per voxel


def _eddies(seed=0) -> GridField:
    """1-jet eddies of sigma 3 to 5 voxels: detail at the scale that 2x downsampling loses."""
    rng = np.random.default_rng(seed)
    n = 40
    mu = rng.normal(size=(n, 3, 3))
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / 3 * np.eye(3)
    src = JetField(
        rng.uniform(3, N - 3, (n, 3)), rng.normal(size=(n, 3)), mu, rng.uniform(3.0, 5.0, n)
    )
    return GridField(sample_velocity(src, GridSpec((N,) * 3, *BOX), dtype=float), *BOX)


def _particles_at(ratio: float, data: GridField) -> int:
    return int(round(N**3 * 3 / (ratio * 7)))  # 0-jets: position, momentum, sigma


def test_3d_fit_at_10_to_1_beats_the_resampling_baselines():
    data = _eddies()
    seen = []
    budget = raw_bytes(data.grid.resolution, 3) / 10
    counts = lattice_for_bytes(*BOX, 0, "float32", budget, guessed_model(3, 0, "float32", {}))
    result = project(
        data,
        ProjectionOptions(counts=counts, method="matrix-free"),
        progress=seen.append,
    )
    rep = result.report
    # the sigma choice ranks converged fits, and each row says so
    assert result.sweep and all(r.converged and r.iterations > 0 for r in result.sweep)
    assert rep["method"].startswith("matrix-free") and rep["iterations"] > 0
    assert rep["convergence"]["converged"] and rep["convergence"]["reason"].startswith("converged")
    # the bar only moves forward, moves during the sigma sweep (5-40 %) and the final fit, and ends
    # full
    assert seen == sorted(seen) and seen[-1] == 1.0
    assert any(0.05 < f < 0.4 for f in seen) and any(0.7 < f < 0.9 for f in seen)
    # real bytes: the .jetz file against the raw float32 samples
    assert rep["compressionRatio"] == pytest.approx(raw_bytes((N,) * 3, 3) / rep["bytes"]["jetz"])
    assert 9 <= rep["compressionRatio"] <= 11.5
    rows = {row["method"]: row for row in rep["comparison"]}
    assert set(rows) == {"particles", "linear resample", "cubic resample", "zfp"}
    for name in ("linear resample", "cubic resample", "zfp"):
        assert rows[name]["bytes"] <= rep["bytes"]["jetz"]  # the baselines get no more bytes
    assert rows["particles"]["bytes"] == rep["bytes"]["jetz"]
    best = min(rows["linear resample"]["relative_l2"], rows["cubic resample"]["relative_l2"])
    assert rep["relativeL2"] < 0.8 * best
    assert rep["verdict"].endswith("the particle field is exactly divergence-free and editable.")
    assert rep["divergence"]["outputAnalyticMax"] < 1e-9 * max(1.0, rep["max"])


def test_project_warm_start_converges_in_fewer_iterations_to_the_same_answer():
    data = _eddies(1)
    opts = dict(
        particles=_particles_at(10, data),
        sigma=2.5,
        method="matrix-free",
        rtol=1e-8,
        misfit_tol=1e-12,
        maxiter=2000,
    )
    cold = project(data, ProjectionOptions(**opts))
    # a fit at the default tolerances, refined below
    quick = project(data, ProjectionOptions(**dict(opts, rtol=1e-6, misfit_tol=1e-3)))
    warm = project(data, ProjectionOptions(**opts), warm_start=quick)
    assert warm.report["warmStart"] == {"given": True, "used": True}
    assert cold.report["converged"] and warm.report["converged"]
    assert warm.report["iterations"] < 0.8 * cold.report["iterations"]
    assert warm.report["relativeL2"] == pytest.approx(cold.report["relativeL2"], rel=1e-6)
    x = data.points()
    a, b = cold.fit.field.velocity(x), warm.fit.field.velocity(x)
    assert np.abs(a - b).max() <= 1e-5 * np.abs(a).max()
    # a fitted scene document works as well, and auto sigma takes the warm start's
    doc = quick.scene_document(data.grid.bounds_min, data.grid.bounds_max)
    again = project(data, ProjectionOptions(**dict(opts, sigma=None)), warm_start=doc)
    assert (
        again.sigma == pytest.approx(2.5) and again.report["iterations"] < cold.report["iterations"]
    )


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(particles=200), "particles but the grid layout has"),
        (dict(sigma=3.0), "sigma 2.5 differs"),
        (dict(order=0, layout="poisson"), "particles"),
    ],
)
def test_warm_start_with_another_layout_is_refused_with_the_reason(change, message):
    data = _eddies(2)
    opts = dict(particles=_particles_at(10, data), sigma=2.5, method="matrix-free", maxiter=5)
    first = project(data, ProjectionOptions(**opts))
    with pytest.raises(ValueError, match=message):
        project(data, ProjectionOptions(**dict(opts, **change)), warm_start=first)


def test_warm_start_of_the_wrong_kind_is_refused():
    data = _eddies(2)
    with pytest.raises(ValueError, match="warm start is 2D"):
        project(
            data,
            ProjectionOptions(particles=100, sigma=2.0),
            warm_start=JetField([[1.0, 1.0]], [[0.0, 1.0]], None, 1.0),
        )
    with pytest.raises(ValueError, match="warm start must be"):
        project(data, ProjectionOptions(particles=100, sigma=2.0), warm_start=[1, 2, 3])


def test_sweep_crop_picks_the_energetic_half_box():
    v = np.zeros((40, 40, 40, 3))
    v[25:35, 5:12, 20:30] = 1.0  # all the energy in one corner region
    data = GridField(v, *((np.zeros(3), np.full(3, 40.0))))
    positions = np.stack(np.meshgrid(*[np.arange(2.0, 40, 4)] * 3, indexing="ij"), -1).reshape(
        -1, 3
    )
    crop, kept = sweep_crop(data, positions, 4.0)
    assert crop.grid.resolution == (20, 20, 20)
    lo, hi = crop.grid.bounds_min, crop.grid.bounds_max
    assert np.all(lo <= [25, 5, 20]) and np.all(hi >= [35, 12, 30])
    assert np.sum(crop.velocity**2) == pytest.approx(np.sum(v**2))
    assert 0 < kept.shape[0] < positions.shape[0] and np.all(
        (kept >= lo - 2.0) & (kept <= hi + 2.0)
    )
