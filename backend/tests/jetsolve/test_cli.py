import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.formats import vdb as vdb_module
from jetsolve.formats.registry import read_field
from jetsolve.formats.vdb import vdb_status

ROOT = Path(__file__).resolve().parents[3]
SPIN = ROOT / "examples" / "spin-2d.json"
TORNADO = ROOT / "examples" / "tornado.json"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_writes_solved_scene_and_prints_report(tmp_path, capsys):
    out = tmp_path / "solved.json"
    code, stdout, _ = run(capsys, "solve", SPIN, "-o", out)
    assert code == 0
    assert "residual" in stdout and "condition" in stdout
    doc = json.loads(out.read_text())
    assert doc["particles"][0]["mu"] and "targetVelocity" not in doc["particles"][0]


def test_solve_reports_removed_trace(tmp_path, capsys):
    doc = json.loads(SPIN.read_text())
    doc["particles"][0]["targetGradient"] = [[1.0, -1.0], [1.0, 0.5]]
    scene = tmp_path / "trace.json"
    scene.write_text(json.dumps(doc))
    code, stdout, _ = run(capsys, "solve", scene, "-o", tmp_path / "o.json")
    assert code == 0 and "removed trace 1.5" in stdout


def test_sample_npz_layout_and_cell_centres(tmp_path, capsys):
    out = tmp_path / "field.npz"
    code, _, _ = run(
        capsys, "sample", TORNADO, "--res", 7, 5, 3, "--bounds", -1, 0, -1, 1, 2, 2, "-o", out
    )
    assert code == 0
    z = np.load(out)
    assert z["velocity"].shape == (7, 5, 3, 3) and z["velocity"].dtype == np.float32
    assert str(z["sampling"]) == "cell" and int(z["format_version"]) == 1
    assert np.allclose(z["bounds_min"], [-1, 0, -1]) and np.allclose(z["bounds_max"], [1, 2, 2])
    # Sample (i, j, k) is the field at the cell centre, 'ij' indexing.
    from jetsolve.scene.document import read_scene_file
    from jetsolve.scene.pipeline import solve_scene

    field = solve_scene(read_scene_file(TORNADO)).field
    i, j, k = 5, 1, 2
    centre = np.array([-1 + (i + 0.5) * 2 / 7, 0 + (j + 0.5) * 2 / 5, -1 + (k + 0.5) * 3 / 3])
    assert np.allclose(
        z["velocity"][i, j, k], field.velocity(centre[None])[0], rtol=1e-6, atol=1e-6
    )


def test_info_json(capsys):
    code, stdout, _ = run(capsys, "info", TORNADO, "--json")
    info = json.loads(stdout)
    assert code == 0 and info["dim"] == 3 and info["max_abs_div"] < 1e-10 and info["particles"] == 8


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d["particles"][0].update(sigma=-1), "/particles/0/sigma"),
        (lambda d: d["particles"][0].update(position=[0, float("nan")]), "/particles/0/position"),
        (lambda d: d["particles"].append(dict(d["particles"][0], id="twin")), "coincide"),
        (lambda d: d.update(schemaVersion=9), "newer"),
    ],
)
def test_bad_scenes_fail_in_one_line_and_write_nothing(tmp_path, capsys, mutate, message):
    doc = json.loads(SPIN.read_text())
    mutate(doc)
    scene = tmp_path / "bad.json"
    scene.write_text(json.dumps(doc))
    out = tmp_path / "out.npz"
    code, _, stderr = run(capsys, "sample", scene, "--res", 4, 4, "-o", out)
    assert code == 2 and message in stderr
    assert stderr.count("\n") == 1 and stderr.startswith("jetsolve: error:")
    assert not out.exists() and not list(tmp_path.glob(".out.npz*"))


def test_unreadable_and_wrong_arguments(tmp_path, capsys):
    code, _, stderr = run(capsys, "info", tmp_path / "missing.json")
    assert code == 2 and "missing.json" in stderr
    (tmp_path / "broken.json").write_text("{ not json")
    code, _, stderr = run(capsys, "info", tmp_path / "broken.json")
    assert code == 2 and "broken.json" in stderr
    code, _, stderr = run(capsys, "sample", SPIN, "--res", 4, 4, 4, "-o", tmp_path / "x.npz")
    assert code == 2 and "--res needs 2 numbers" in stderr
    code, _, stderr = run(capsys, "sample", SPIN, "--res", 4, 4, "-o", tmp_path / "x.vtk")
    assert code == 2 and "unsupported output format" in stderr


def test_console_script_help():
    exe = Path(sys.executable).parent / "jetsolve"
    done = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0
    for command in ("solve", "sample", "info"):
        assert command in done.stdout


# -- export formats (sample -o FILE.ext, particles, streamlines) ----------------


@pytest.fixture
def ref_npz(tmp_path, capsys):
    out = tmp_path / "ref.npz"
    assert (
        run(capsys, "sample", TORNADO, "--res", 7, 5, 3, "--bounds", -1, 0, -1, 1, 2, 2, "-o", out)[
            0
        ]
        == 0
    )
    return np.load(out)


@pytest.mark.parametrize("ext", ["npz", "fga", "vf", "vti", "vdb"])
def test_sample_writes_every_grid_format(tmp_path, capsys, ext, ref_npz):
    if ext == "vdb" and not vdb_status().available:
        pytest.skip(vdb_status().reason)
    out = tmp_path / f"field.{ext}"
    report = tmp_path / "report.json"
    code, stdout, _ = run(
        capsys,
        "sample",
        TORNADO,
        "--res",
        7,
        5,
        3,
        "--bounds",
        -1,
        0,
        -1,
        1,
        2,
        2,
        "-o",
        out,
        "--report",
        report,
    )
    assert code == 0 and "by finite differences" in stdout
    field = (
        read_field(out, bounds_min=[-1, 0, -1], bounds_max=[1, 2, 2])
        if ext == "vf"
        else read_field(out)
    )
    assert field.resolution == (7, 5, 3)
    np.testing.assert_allclose(field.velocity, ref_npz["velocity"], rtol=1e-6, atol=1e-7)
    doc = json.loads(report.read_text())
    assert doc["format"] == ext and doc["analyticMaxAbsDiv"] < 1e-10 and doc["fdMaxAbsDiv"] > 0


def test_sample_unreal_preset_and_normalize(tmp_path, capsys, ref_npz):
    out = tmp_path / "u.fga"
    code, stdout, _ = run(
        capsys,
        "sample",
        TORNADO,
        "--res",
        7,
        5,
        3,
        "--bounds",
        -1,
        0,
        -1,
        1,
        2,
        2,
        "--preset",
        "unreal",
        "--normalize",
        "-o",
        out,
    )
    assert code == 0 and "normalised: velocities scaled by" in stdout
    field = read_field(out)
    v = ref_npz["velocity"]
    scale = 1 / np.linalg.norm(v, axis=-1).max()
    assert field.resolution == (7, 3, 5)
    np.testing.assert_allclose(field.bounds_max, [100, 200, 200])
    np.testing.assert_allclose(
        field.velocity[2, 1, 4], v[2, 4, 1][[0, 2, 1]] * scale, rtol=1e-5, atol=1e-7
    )


def test_sample_fga_past_128_warns(tmp_path, capsys):
    code, stdout, _ = run(capsys, "sample", SPIN, "--res", 130, 2, "-o", tmp_path / "big.fga")
    assert code == 0 and "warning: FGA size 130x2x1 exceeds Unreal's limit of 128" in stdout


def test_sample_vdb_unavailable_exits_2_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(vdb_module.PYTHON_ENV, str(tmp_path / "no-python"))
    code, _, stderr = run(capsys, "sample", TORNADO, "--res", 4, 4, 4, "-o", tmp_path / "f.vdb")
    assert code == 2 and "unavailable" in stderr and "python3-openvdb" in stderr
    assert stderr.count("\n") == 1 and list(tmp_path.iterdir()) == []


def test_streamlines_obj_and_ply(tmp_path, capsys):
    code, stdout, _ = run(capsys, "streamlines", SPIN, "--max-lines", 5, "-o", tmp_path / "l.obj")
    assert code == 0 and "wrote" in stdout
    text = (tmp_path / "l.obj").read_text().splitlines()
    nverts = sum(t.startswith("v ") for t in text)
    indices = [int(i) for t in text if t.startswith("l ") for i in t.split()[1:]]
    assert 1 <= sum(t.startswith("l ") for t in text) <= 5 and sorted(indices) == list(
        range(1, nverts + 1)
    )
    assert all(t.split()[3] == "0" for t in text if t.startswith("v "))  # 2D scene: z = 0
    code, _, _ = run(capsys, "streamlines", TORNADO, "--max-lines", 5, "-o", tmp_path / "l.ply")
    assert code == 0 and (tmp_path / "l.ply").read_text().startswith("ply\nformat ascii 1.0\n")
    code, _, stderr = run(capsys, "streamlines", SPIN, "-o", tmp_path / "l.svg")
    assert code == 2 and "unsupported output format '.svg'" in stderr


def test_particles_csv(tmp_path, capsys):
    code, _, _ = run(capsys, "particles", TORNADO, "-o", tmp_path / "p.csv")
    lines = (tmp_path / "p.csv").read_text().splitlines()
    assert code == 0 and lines[0].startswith("x,y,z,px,py,pz,mu_00") and len(lines) == 9


def test_console_entry_runs_one_blas_thread_unless_told(monkeypatch, capsys):
    import os

    from jetsolve._entry import main as entry

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    assert entry(["info", str(SPIN)]) == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    assert entry(["info", str(SPIN)]) == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == "2"


def test_importing_jetsolve_loads_no_numpy():
    code = "import sys, jetsolve; print('numpy' in sys.modules); print(jetsolve.JetField.__name__)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.split() == ["False", "JetField"]
