"""project_to_ratio: the .jetz file is R:1 against the raw float32 samples, in real bytes."""

import math

import numpy as np
import pytest

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit import ratio_fit, side_process
from jetsolve.fit.baselines import raw_bytes
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.fit.ratio_fit import (
    MAX_ANISOTROPY,
    FileModel,
    lattice_for_bytes,
    predicted_bytes,
    project_to_ratio,
)
from jetsolve.formats.jetz import read_jetz


def _field(d: int, n: int, seed=0) -> GridField:
    """Eddies of a random JetField plus a compressible part."""
    rng = np.random.default_rng(seed)
    box = (np.zeros(d), np.full(d, float(n)))
    grid = GridSpec((n,) * d, *box)
    src = JetField(
        rng.uniform(2, n - 2, (25, d)), rng.normal(size=(25, d)), None, rng.uniform(2.0, 5.0, 25)
    )
    v = sample_velocity(src, grid, dtype=float)
    v[..., 0] += 0.2 * np.cos(grid.points()[:, 1] / 4.0).reshape(v.shape[:-1])
    return GridField(v, *box)


@pytest.mark.parametrize(
    "d, n, ratio, precision",
    [(2, 64, 10, "float32"), (2, 64, 30, "float16"), (3, 20, 10, "float32")],
)
def test_the_written_file_is_within_5_percent_of_raw_over_r(d, n, ratio, precision):
    data = _field(d, n)
    fit = project_to_ratio(data, ratio, ProjectionOptions(precision=precision))
    result = fit.result
    raw = raw_bytes(data.grid.resolution, d)
    assert raw == n**d * d * 4
    size = len(result.jetz)
    assert abs(size - raw / ratio) <= 0.05 * raw / ratio, (size, raw / ratio)
    rep = result.report
    assert rep["bytes"]["jetz"] == size and rep["compressionRatio"] == pytest.approx(raw / size)
    assert rep["ratio"]["target"] == ratio and rep["ratio"]["file"] == size
    # the file is the fit: a lattice of the chosen order, readable, in the asked precision
    back = read_jetz(result.jetz)
    assert back.layout == "lattice" and back.count == rep["particles"]
    assert back.order == rep["order"] == rep["ratio"]["chosenOrder"]
    assert rep["storage"]["precision"] == precision
    # float16 rounds, and so does a float32 file sized past the budget (its mantissas): the
    # added error is measured and stays far below the fit's own
    bits = rep["storage"]["mantissaBits"]
    assert rep["ratio"]["mantissaBits"] == bits and 10 <= bits <= 23
    assert (rep["storage"]["addedRelativeL2"] > 0) == (precision == "float16" or bits < 23)
    assert rep["storage"]["addedRelativeL2"] <= 0.05 * rep["relativeL2"]
    assert size <= raw / ratio or bits == 23  # rounding only ever brings a file within the budget
    # each order tried, the winner has the least held-out error, converged sweeps
    tried = {t["order"]: t for t in rep["ratio"]["orders"]}
    assert set(tried) == {0, 1}
    assert tried[rep["order"]]["holdoutError"] == min(t["holdoutError"] for t in tried.values())
    assert result.sweep and all(row.converged for row in result.sweep)
    assert rep["convergence"]["converged"]


def test_a_given_order_and_sigma_are_kept():
    data = _field(2, 64, seed=1)
    rep = project_to_ratio(data, 12, ProjectionOptions(sigma=3.0), orders=(1,)).result.report
    assert rep["order"] == 1 and rep["sigma"] == 3.0 and rep["ratio"]["orders"][0]["order"] == 1
    raw = raw_bytes(data.grid.resolution, 2)
    assert abs(rep["bytes"]["jetz"] - raw / 12) <= 0.05 * raw / 12


def test_the_lattice_is_the_fullest_that_fits_the_bytes():
    lo, hi = np.zeros(3), np.array([40.0, 20.0, 20.0])
    model = FileModel(700.0, 0.9)
    counts = lattice_for_bytes(lo, hi, 0, "float32", 20_000, model)
    n = math.prod(counts)
    assert predicted_bytes(n, 3, 0, "float32", model) <= 20_000
    # close to the most particles the bytes hold: a small lattice may stretch its spacings
    # (up to MAX_ANISOTROPY) to get there
    assert predicted_bytes(int(n * 1.05), 3, 0, "float32", model) > 20_000
    spacing = (hi - lo) / np.array(counts)
    assert spacing.max() <= MAX_ANISOTROPY * spacing.min()
    assert lattice_for_bytes(lo, hi, 1, "float32", 100, model) is None


def test_ratios_that_hold_nothing_are_refused():
    data = _field(2, 16)
    with pytest.raises(ValueError, match="hold no particle file"):
        project_to_ratio(data, 1000, ProjectionOptions())
    with pytest.raises(ValueError, match="ratio must be > 1"):
        project_to_ratio(data, 0.5, ProjectionOptions())


def _recording_side_processes(monkeypatch) -> list:
    """The side processes ratio_fit starts from now on (each a real spawned process)."""
    started = []

    class Recording(side_process.SideProcess):
        def __init__(self, *args, **kwargs):
            started.append(args)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(ratio_fit, "SideProcess", Recording)
    return started


def test_two_cores_give_the_fit_of_one(monkeypatch):
    """Two cores sweep the orders side by side (one in a spawned process) and run the final
    fit's products on two threads: the same trials, order, sigma and error as one core."""
    data = _field(3, 20)
    monkeypatch.setattr(ratio_fit, "SIDE_PROCESS_MIN_SAMPLES", 20**3)
    started = _recording_side_processes(monkeypatch)
    one = project_to_ratio(data, 10, ProjectionOptions(cores=1))
    assert started == []
    two = project_to_ratio(data, 10, ProjectionOptions(cores=2))
    assert len(started) == 1  # the 1-jet sweep ran in a side process
    assert [t.order for t in two.trials] == [t.order for t in one.trials] == [0, 1]
    for a, b in zip(one.trials, two.trials, strict=True):
        assert a.counts == b.counts and a.sigma == b.sigma
        assert b.holdout_error == pytest.approx(a.holdout_error, rel=1e-6)
    r1, r2 = one.result.report, two.result.report
    assert r2["order"] == r1["order"]
    assert r2["relativeL2"] == pytest.approx(r1["relativeL2"], rel=1e-6)


def test_a_field_smaller_than_the_threshold_sweeps_both_orders_here(monkeypatch):
    """Below SIDE_PROCESS_MIN_SAMPLES a spawn costs more than the sweep it would take over."""
    started = _recording_side_processes(monkeypatch)
    small = _field(2, 32)
    assert math.prod(small.grid.resolution) < ratio_fit.SIDE_PROCESS_MIN_SAMPLES
    fit = project_to_ratio(small, 8, ProjectionOptions(cores=2))
    assert started == [] and [t.order for t in fit.trials] == [0, 1]


def test_cores_must_be_a_whole_number_of_at_least_one():
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="cores must be an integer >= 1"):
            ProjectionOptions(cores=bad)
