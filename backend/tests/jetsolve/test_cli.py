import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jetsolve.cli import main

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
    code, _, _ = run(capsys, "sample", TORNADO, "--res", 7, 5, 3, "--bounds", -1, 0, -1, 1, 2, 2, "-o", out)
    assert code == 0
    z = np.load(out)
    assert z["velocity"].shape == (7, 5, 3, 3) and z["velocity"].dtype == np.float32
    assert str(z["sampling"]) == "cell" and int(z["format_version"]) == 1
    assert np.allclose(z["bounds_min"], [-1, 0, -1]) and np.allclose(z["bounds_max"], [1, 2, 2])
    # Sample (i, j, k) is the field at the cell centre, 'ij' indexing.
    from jetsolve.pipeline import solve_scene
    from jetsolve.scene import read_scene_file

    field = solve_scene(read_scene_file(TORNADO)).field
    i, j, k = 5, 1, 2
    centre = np.array([-1 + (i + 0.5) * 2 / 7, 0 + (j + 0.5) * 2 / 5, -1 + (k + 0.5) * 3 / 3])
    assert np.allclose(z["velocity"][i, j, k], field.velocity(centre[None])[0], rtol=1e-6, atol=1e-6)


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
