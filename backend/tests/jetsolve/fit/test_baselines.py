"""The naive baselines at the particle file's bytes: budgets, errors, and the verdict's words."""

import numpy as np
import pytest
import zfpy

from jetsolve.field.grid_field import GridField
from jetsolve.fit.baselines import (
    METHODS,
    Baseline,
    BudgetTooSmall,
    ErrorMetrics,
    compare_baselines,
    error_metrics,
    grid_baselines,
    particle_entry,
    raw_bytes,
    resample_baseline,
    resample_shape,
    verdict,
    zfp_baseline,
)
from jetsolve.formats.divergence import divergence

RES = {2: (48, 36), 3: (20, 16, 12)}


def swirl(points: np.ndarray) -> np.ndarray:
    """A smooth divergence-free velocity at points (m, d) of the unit box."""
    x, y = points[:, 0], points[:, 1]
    u = np.stack([np.sin(np.pi * x) * np.cos(np.pi * y), -np.cos(np.pi * x) * np.sin(np.pi * y)])
    if points.shape[1] == 3:
        u = np.concatenate([u, 0.5 * np.cos(2 * np.pi * x)[None] + 0 * points[:, 2][None]])
    return u.T


def grid_data(d: int) -> GridField:
    """swirl sampled at the cell centres of RES[d] in the unit box, as a fit reads it."""
    res = RES[d]
    axes = [(np.arange(n) + 0.5) / n for n in res]
    pts = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    return GridField(swirl(pts).reshape(*res, d), np.zeros(d), np.ones(d))


def _budgets(d):
    """Budgets from about the least zfp stream to half the raw samples."""
    raw = raw_bytes(RES[d], d)
    return [raw // 40, raw // 15, raw // 6, raw // 2]


@pytest.mark.parametrize("d", [2, 3])
def test_no_baseline_takes_more_bytes_than_the_budget(d):
    data = grid_data(d)
    raw = raw_bytes(RES[d], d)
    for budget in [24, 100, 333, raw // 100, *_budgets(d), raw - 1, raw, 2 * raw]:
        for base in grid_baselines(data, budget):
            assert 0 < base.nbytes <= budget, (base.method, budget)


@pytest.mark.parametrize("d", [2, 3])
def test_zfp_counts_its_real_streams_at_the_highest_rate_that_fits(d):
    data = grid_data(d)
    block = 4**d
    for budget in _budgets(d):
        base = zfp_baseline(data.velocity, data.grid.spacing, budget)
        parts = [np.ascontiguousarray(data.velocity[..., k], np.float32) for k in range(d)]

        def size(rate, parts=parts):
            return sum(len(zfpy.compress_numpy(p, rate=rate)) for p in parts)

        assert size(base.setting["rate"]) == base.nbytes
        assert base.setting["rate"] < 32 and size(base.setting["rate"] + 1 / block) > budget


@pytest.mark.parametrize("d", [2, 3])
def test_the_resampled_grid_is_the_largest_that_fits(d):
    res = np.array(RES[d])
    for budget in _budgets(d):
        shape = np.array(resample_shape(res, d, budget))
        assert np.prod(shape) * d * 4 <= budget and np.all(shape <= res)
        for k in range(d):
            grown = shape.copy()
            grown[k] += 1
            assert grown[k] > res[k] or np.prod(grown) * d * 4 > budget
        ratio = shape / res
        assert ratio.max() - ratio.min() <= 2.0 / shape.min()  # the aspect ratio, to whole counts
    assert resample_shape(res, d, raw_bytes(res, d)) == tuple(res)
    with pytest.raises(BudgetTooSmall, match="one sample takes"):
        resample_shape(res, d, 4 * d - 1)


@pytest.mark.parametrize("d", [2, 3])
def test_errors_decrease_as_the_budget_grows(d):
    data = grid_data(d)
    rows = [grid_baselines(data, b) for b in _budgets(d)]
    for k, method in enumerate(METHODS):
        errors = [row[k].metrics.relative_l2 for row in rows]
        assert all(row[k].method == method for row in rows)
        assert all(a > b for a, b in zip(errors, errors[1:])), (method, errors)


@pytest.mark.parametrize("d", [2, 3])
def test_zfp_at_a_generous_budget_is_near_lossless(d):
    data = grid_data(d)
    base = zfp_baseline(data.velocity, data.grid.spacing, raw_bytes(RES[d], d) + 1000)
    assert base.setting["rate"] == 32
    assert base.metrics.relative_l2 < 1e-6
    assert base.metrics.max_abs < 1e-6


@pytest.mark.parametrize("d", [2, 3])
def test_cubic_reproduces_a_smooth_field_better_than_linear(d):
    data = grid_data(d)
    for budget in _budgets(d):
        linear, cubic = (
            resample_baseline(data.velocity, data.grid.spacing, budget, o) for o in (1, 3)
        )
        assert linear.setting == cubic.setting
        assert cubic.metrics.relative_l2 < 0.8 * linear.metrics.relative_l2


def test_baselines_read_the_samples_a_fit_reads():
    """GridField's velocity in 'ij' order, at its own spacing: the particles' view of the grid."""
    data = grid_data(3)
    exact = particle_entry(
        swirl(data.points()).reshape(data.velocity.shape), data.velocity, data.grid.spacing, 1
    )
    assert exact.metrics.relative_l2 < 1e-14  # the same points, to rounding
    full = raw_bytes(RES[3], 3)
    for base in grid_baselines(data, full):
        assert base.metrics.relative_l2 < 1e-6, base.method  # each rebuilds those very samples
    lossless = resample_baseline(data.velocity, data.grid.spacing, full, 3)
    want = np.abs(divergence(data.velocity, data.grid.spacing))
    assert lossless.metrics.divergence_max == pytest.approx(want.max(), rel=1e-4)  # float32
    got = grid_baselines(data, full // 20)
    same = compare_baselines(
        data.values().reshape(data.velocity.shape), data.grid.spacing, full // 20
    )
    assert got == same


def test_error_metrics_of_a_known_error():
    data = grid_data(2)
    v = data.velocity
    offset = np.array([3e-3, -4e-3])  # |offset| = 5e-3 at every sample
    m = error_metrics(v + offset, v, data.grid.spacing)
    assert m.relative_l2 == pytest.approx(
        5e-3 * np.sqrt(v.shape[0] * v.shape[1]) / np.linalg.norm(v)
    )
    assert m.max_abs == pytest.approx(4e-3)
    assert m.p50 == m.p90 == m.p99 == pytest.approx(5e-3)
    div = np.abs(divergence(v, data.grid.spacing))
    assert m.divergence_mean == pytest.approx(div.mean()) and m.divergence_max == pytest.approx(
        div.max()
    )
    with pytest.raises(ValueError, match="shape"):
        error_metrics(v[:-1], v, data.grid.spacing)


def test_a_budget_below_every_baseline_leaves_none():
    data = grid_data(2)
    assert compare_baselines(data.velocity, data.grid.spacing, 7) == []
    with pytest.raises(BudgetTooSmall, match="no zfp stream"):
        zfp_baseline(data.velocity, data.grid.spacing, 40)


# --- the verdict ---------------------------------------------------------------------------


def _entry(method, error, nbytes=1000):
    return Baseline(method, nbytes, {}, ErrorMetrics(error, error, error, error, error, 0.0, 0.0))


def test_the_verdict_names_the_particles_when_they_win():
    data = grid_data(2)
    budget = raw_bytes(RES[2], 2) // 60
    baselines = grid_baselines(data, budget)
    rng = np.random.default_rng(0)
    close = data.velocity + 1e-6 * rng.normal(size=data.velocity.shape)
    particles = particle_entry(close, data.velocity, data.grid.spacing, budget)
    assert all(b.metrics.relative_l2 > particles.metrics.relative_l2 for b in baselines)
    text = verdict(particles, baselines, divergence_free=True)
    assert text.startswith("The particles keep the least error at")
    assert "lose" not in text.split(";")[0]
    for b in baselines:
        name = b.method if b.method == "zfp" else f"the {b.method}"
        assert f"{name} loses " in text
    assert text.endswith("the particle field is exactly divergence-free and editable.")


def test_the_verdict_names_zfp_when_it_wins():
    data = grid_data(2)
    budget = raw_bytes(RES[2], 2) // 6
    baselines = grid_baselines(data, budget)
    zfp = baselines[2]
    far = 1.02 * data.velocity
    particles = particle_entry(far, data.velocity, data.grid.spacing, budget)
    ratio = particles.metrics.relative_l2 / zfp.metrics.relative_l2
    assert ratio > 10
    text = verdict(particles, baselines)
    assert text.startswith(f"zfp keeps {ratio:.0f}x less error than the particles: the least error")
    assert "divergence-free" not in text and text.endswith("the particle field is editable.")


def test_the_verdict_follows_the_numbers_it_is_given():
    particles = _entry("particles", 0.03)
    baselines = [_entry(METHODS[0], 0.02), _entry(METHODS[1], 0.01), _entry(METHODS[2], 0.06)]
    text = verdict(particles, baselines)
    assert text.startswith("The cubic resample keeps 3.0x less error than the particles")
    assert "the linear resample keeps 1.5x less error than the particles" in text
    assert "zfp loses 2.0x more than the particles" in text
    tie = verdict(_entry("particles", 0.0101), [_entry(METHODS[2], 0.01)])
    assert tie.startswith("zfp matches the particles")
    exact = verdict(_entry("particles", 0.0), [_entry(METHODS[2], 0.01)])
    assert exact.startswith("The particles keep the least error")
    assert "zfp loses 1% where the particles are exact" in exact
