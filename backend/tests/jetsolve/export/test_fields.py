"""export_field end to end: values, reports, warnings, cancel, VDB availability, point lists
and polylines."""

import csv
import json

import numpy as np
import pytest

from jetsolve.errors import Cancelled
from jetsolve.export.fields import export_field, export_velocity
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec
from jetsolve.formats import vdb as vdb_module
from jetsolve.formats.axes import get_preset
from jetsolve.formats.particles import particle_table, write_particles_csv, write_particles_json
from jetsolve.formats.polylines import prepare_lines, write_obj, write_ply
from jetsolve.formats.registry import read_field
from jetsolve.formats.vdb import VdbUnavailable, vdb_status

RNG = np.random.default_rng(7)


def make_field(d=3, n=6, order=1):
    q = RNG.uniform(-0.6, 0.6, (n, d))
    p = RNG.normal(size=(n, d))
    mu = RNG.normal(size=(n, d, d)) if order else None
    if mu is not None:
        mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] * np.eye(d) / d
    return JetField(q, p, mu, sigma=0.5)


def test_samples_are_the_field_at_cell_centres(tmp_path):
    field = make_field()
    grid = GridSpec((7, 5, 3), [-1, 0, -1], [1, 2, 2])
    export_field(field, grid, tmp_path / "f.npz")
    v = read_field(tmp_path / "f.npz").velocity
    idx = np.array([5, 1, 2])
    centre = grid.bounds_min + (idx + 0.5) * grid.spacing
    np.testing.assert_allclose(v[tuple(idx)], field.velocity(centre[None])[0], rtol=1e-6, atol=1e-7)


def test_report_divergence_is_discretisation_only_and_shrinks_with_h(tmp_path):
    field = make_field()
    reports = [
        export_field(field, GridSpec((n, n, n), [-1] * 3, [1] * 3), tmp_path / f"f{n}.npz")
        for n in (16, 32)
    ]
    coarse, fine = reports
    assert (
        coarse.analytic_max_abs_div < 1e-10 * coarse.max_speed
        and coarse.analytic_probe_points > 100
    )
    assert coarse.fd_max_abs_div > 1e-6 and coarse.fd_mean_abs_div <= coarse.fd_max_abs_div
    # central differences inside are O(h^2), one-sided ones at the faces O(h): at least halved.
    assert fine.fd_max_abs_div < 0.6 * coarse.fd_max_abs_div
    assert fine.fd_mean_abs_div < 0.5 * coarse.fd_mean_abs_div


def test_normalize_scales_max_speed_to_one_and_reports_the_scale(tmp_path):
    field = make_field()
    grid = GridSpec((6, 6, 6), [-1] * 3, [1] * 3)
    raw = export_field(field, grid, tmp_path / "raw.npz")
    norm = export_field(field, grid, tmp_path / "n.npz", normalize=True)
    v_raw = read_field(tmp_path / "raw.npz").velocity
    v = read_field(tmp_path / "n.npz").velocity
    assert norm.normalized and np.isclose(norm.normalization_scale, 1 / raw.max_speed)
    assert np.isclose(np.linalg.norm(v, axis=-1).max(), 1.0, rtol=1e-6)
    np.testing.assert_allclose(v, v_raw * norm.normalization_scale, rtol=1e-6, atol=1e-7)
    assert np.isclose(norm.fd_max_abs_div, raw.fd_max_abs_div * norm.normalization_scale, rtol=1e-5)


@pytest.mark.parametrize(
    "shape, value, message",
    [
        ((129, 2, 2), 1.0, "exceeds Unreal's limit of 128"),
        ((4, 4, 4), 1e5, "overflow"),
        ((4, 4, 4), 1e-6, "half floats lose precision"),
    ],
)
def test_fga_warnings(tmp_path, shape, value, message):
    v = np.full((*shape, 3), value) * np.linspace(0.5, 1.0, 3)
    report = export_velocity(v, [0, 0, 0], [1, 1, 1], tmp_path / "f.fga")
    assert any(message in w for w in report.warnings), report.warnings


def test_fga_without_problems_has_no_warnings(tmp_path):
    v = RNG.uniform(-2, 2, (8, 6, 4, 3))
    assert export_velocity(v, [0, 0, 0], [1, 1, 1], tmp_path / "f.fga").warnings == ()


def test_cancel_leaves_nothing_and_progress_is_monotone(tmp_path, monkeypatch):
    from jetsolve.field import sampling as sampling

    monkeypatch.setattr(sampling, "POINTS_PER_SLAB", 1 << 12)  # several slabs on a small grid
    field = make_field()
    grid = GridSpec((40, 40, 41), [-1] * 3, [1] * 3)
    seen = []
    export_field(field, grid, tmp_path / "ok.vti", progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) > 2
    calls = []

    def stop():
        calls.append(1)
        return len(calls) > 1

    with pytest.raises(Cancelled):
        export_field(field, grid, tmp_path / "cancelled.vti", should_stop=stop)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.vti"]


def test_vdb_unavailable_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv(vdb_module.PYTHON_ENV, str(tmp_path / "no-python"))
    status = vdb_status()
    assert (
        not status.available
        and "does not exist" in status.reason
        and "python3-openvdb" in status.reason
    )
    with pytest.raises(VdbUnavailable, match="VDB is unavailable"):
        export_field(make_field(), GridSpec((3, 3, 3), [-1] * 3, [1] * 3), tmp_path / "f.vdb")
    with pytest.raises(VdbUnavailable):
        read_field(tmp_path / "f.vdb")
    assert list(tmp_path.iterdir()) == []


def test_vdb_binding_missing_is_reported(tmp_path, monkeypatch):
    """An interpreter without pyopenvdb (our venv's) answers why."""
    import sys

    monkeypatch.setenv(vdb_module.PYTHON_ENV, sys.executable)
    status = vdb_status()
    assert (
        not status.available
        and "not installed" in status.reason
        and "python3-openvdb" in status.reason
    )


@pytest.mark.parametrize("name", ["identity", "unreal", "unity", "blender"])
def test_mapped_particles_make_the_mapped_field(name):
    """q' = s R q, p' = R p, mu' = s R mu R^T, sigma' = s sigma reproduce u'(s R x) = R u(x)."""
    field = make_field(order=1)
    preset = get_preset(name)
    table = particle_table(field, preset)
    mapped = JetField(table.positions, table.momenta, table.mu, table.sigma)
    x = RNG.uniform(-1, 1, (20, 3))
    r = preset.matrix
    np.testing.assert_allclose(
        mapped.velocity(preset.scale * x @ r.T), field.velocity(x) @ r.T, rtol=1e-9, atol=1e-12
    )


def test_particle_point_lists(tmp_path):
    field = make_field(order=1)
    table = particle_table(field)
    write_particles_csv(tmp_path / "p.csv", table)
    write_particles_json(tmp_path / "p.json", table)
    with open(tmp_path / "p.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert (
        len(rows) == field.n
        and float(rows[2]["mu_01"]) == field.mu[2, 0, 1]
        and float(rows[2]["pz"]) == field.momenta[2, 2]
    )
    doc = json.loads((tmp_path / "p.json").read_text())
    assert doc["dim"] == 3 and doc["particles"][4]["mu"] == field.mu[4].tolist()
    with pytest.raises(ValueError, match="needs a 3D scene"):
        particle_table(make_field(d=2), get_preset("unreal"))


def test_polylines_obj_and_ply(tmp_path):
    lines = prepare_lines(
        [np.array([[0, 0], [1, 0], [1, 1.5]]), np.array([[2, 2]]), np.array([[0, 1], [0, 2]])]
    )
    assert len(lines) == 2  # the one-point line is dropped
    write_obj(tmp_path / "l.obj", lines)
    write_ply(tmp_path / "l.ply", lines, [np.array([1, 2, 3.0]), np.array([4, 5.0])])
    text = (tmp_path / "l.obj").read_text().splitlines()
    verts = [list(map(float, t.split()[1:])) for t in text if t.startswith("v ")]
    polys = [list(map(int, t.split()[1:])) for t in text if t.startswith("l ")]
    assert polys == [[1, 2, 3], [4, 5]] and verts[2] == [1.0, 1.5, 0.0]
    ply = (tmp_path / "l.ply").read_text().splitlines()
    end = ply.index("end_header")
    assert "element vertex 5" in ply and "element edge 3" in ply
    assert ply[end + 1 :][5:] == ["0 1", "1 2", "3 4"] and ply[end + 3] == "1 1.5 0 3"
    unreal = prepare_lines([np.array([[1.0, 2.0, 3.0], [0, 0, 0]])], get_preset("unreal"))
    np.testing.assert_allclose(unreal[0][0], [100, 300, 200])
