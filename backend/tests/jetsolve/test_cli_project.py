"""``jetsolve project``: --warm-start, the solver options, --ratio and the .jetz file that the
scene commands read."""

import json

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.jetz import read_jetz

N = 16


def _field_file(tmp_path):
    rng = np.random.default_rng(0)
    box = (np.zeros(3), np.full(3, float(N)))
    src = JetField(
        rng.uniform(3, N - 3, (12, 3)), rng.normal(size=(12, 3)), None, rng.uniform(2.5, 4.0, 12)
    )
    v = sample_velocity(src, GridSpec((N,) * 3, *box), dtype=np.float32)
    path = tmp_path / "field.npz"
    np.savez(
        path,
        velocity=v,
        bounds_min=box[0],
        bounds_max=box[1],
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    return path


def test_warm_start_from_a_fitted_scene(tmp_path, capsys):
    field = _field_file(tmp_path)
    first, second = tmp_path / "first.json", tmp_path / "second.json"
    common = [
        "project",
        str(field),
        "--particles",
        "216",
        "--sigma",
        "3",
        "--method",
        "matrix-free",
    ]
    assert (
        main(
            common
            + ["--max-iterations", "4", "-o", str(first), "--report", str(tmp_path / "r1.json")]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "matrix-free CG" in out and "from the warm start" not in out
    assert (
        main(
            common
            + ["--warm-start", str(first), "-o", str(second), "--report", str(tmp_path / "r2.json")]
        )
        == 0
    )
    assert "from the warm start" in capsys.readouterr().out
    r1, r2 = (json.loads((tmp_path / f"r{k}.json").read_text()) for k in (1, 2))
    assert r2["warmStart"] == {"given": True, "used": True} and r1["warmStart"]["given"] is False
    assert r2["relativeL2"] < r1["relativeL2"]  # the warm start went on from the 4-iteration fit
    assert len(json.loads(second.read_text())["particles"]) == 216


def test_warm_start_that_does_not_match_or_cannot_be_read(tmp_path, capsys):
    field = _field_file(tmp_path)
    first = tmp_path / "first.json"
    assert (
        main(
            [
                "project",
                str(field),
                "--particles",
                "216",
                "--sigma",
                "3",
                "--max-iterations",
                "3",
                "--method",
                "matrix-free",
                "-o",
                str(first),
            ]
        )
        == 0
    )
    capsys.readouterr()
    out = tmp_path / "x.json"
    code = main(
        [
            "project",
            str(field),
            "--particles",
            "64",
            "--sigma",
            "3",
            "--warm-start",
            str(first),
            "-o",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert (
        code == 2
        and "warm start has 216 particles but the grid layout has 64" in err
        and not out.exists()
    )
    code = main(
        ["project", str(field), "--warm-start", str(tmp_path / "missing.json"), "-o", str(out)]
    )
    assert code == 2 and "missing.json" in capsys.readouterr().err and not out.exists()
    code = main(["project", str(field), "--max-iterations", "0", "-o", str(out)])
    assert code == 2 and "maxiter must be >= 1" in capsys.readouterr().err


def _plume_file(tmp_path, n=48):
    """A 2D field made with jetsolve: eddies of a JetField plus a compressible part."""
    rng = np.random.default_rng(3)
    box = (np.zeros(2), np.full(2, float(n)))
    grid = GridSpec((n, n), *box)
    src = JetField(
        rng.uniform(3, n - 3, (20, 2)), rng.normal(size=(20, 2)), None, rng.uniform(2.0, 5.0, 20)
    )
    v = sample_velocity(src, grid, dtype=float)
    v[..., 1] += 0.2 * np.sin(grid.points()[:, 0] / 5.0).reshape(n, n)
    path = tmp_path / "plume.npz"
    np.savez(
        path,
        velocity=v.astype(np.float32),
        bounds_min=box[0],
        bounds_max=box[1],
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    return path


def test_ratio_writes_a_jetz_file_of_that_many_real_bytes(tmp_path, capsys):
    field = _plume_file(tmp_path)
    out, report_path = tmp_path / "fit.jetz", tmp_path / "r.json"
    assert (
        main(["project", str(field), "--ratio", "10", "-o", str(out), "--report", str(report_path)])
        == 0
    )
    raw = 48 * 48 * 2 * 4
    size = out.stat().st_size
    assert abs(size - raw / 10) <= 0.05 * raw / 10
    report = json.loads(report_path.read_text())
    assert report["bytes"]["jetz"] == size and report["compressionRatio"] == pytest.approx(
        raw / size
    )
    assert report["inputBytes"] == field.stat().st_size
    assert report["inputRatio"] == pytest.approx(field.stat().st_size / size)
    methods = [row["method"] for row in report["comparison"]]
    assert methods == ["particles", "linear resample", "cubic resample", "zfp"]
    assert report["verdict"] and report["convergence"]["converged"]
    printed = capsys.readouterr().out
    assert "against the raw float32 samples" in printed and report["verdict"] in printed
    # rounded mantissas (a file sized past the budget) are said with the error they add
    bits = report["storage"]["mantissaBits"]
    assert (f"mantissas rounded to {bits} bits" in printed) == (bits < 23)
    particles = read_jetz(out)
    assert particles.layout == "lattice" and particles.count == report["particles"]


def test_every_scene_command_reads_a_jetz_file(tmp_path, capsys):
    field = _plume_file(tmp_path)
    fit = tmp_path / "fit.jetz"
    assert main(["project", str(field), "--ratio", "20", "--order", "0", "-o", str(fit)]) == 0
    count = read_jetz(fit).count
    capsys.readouterr()
    assert main(["info", str(fit), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["particles"] == info["free"] == count and info["max_abs_div"] < 1e-8
    assert info["bounds"] == {"min": [0.0, 0.0], "max": [48.0, 48.0]}
    assert main(["sample", str(fit), "--res", "24", "24", "-o", str(tmp_path / "s.npz")]) == 0
    sampled = np.load(tmp_path / "s.npz")["velocity"]
    assert sampled.shape == (24, 24, 2) and np.abs(sampled).max() > 0
    assert main(["particles", str(fit), "-o", str(tmp_path / "p.csv")]) == 0
    assert len((tmp_path / "p.csv").read_text().splitlines()) == count + 1
    lines = tmp_path / "l.obj"
    assert main(["streamlines", str(fit), "--max-lines", "5", "-o", str(lines)]) == 0
    assert " l " in lines.read_text() or "\nl " in lines.read_text()


def test_a_json_output_is_still_a_scene_and_float16_reports_its_error(tmp_path):
    field = _plume_file(tmp_path)
    scene_path, report_path = tmp_path / "fit.json", tmp_path / "r.json"
    argv = ["project", str(field), "--ratio", "20", "--precision", "float16", "--order", "0"]
    assert main(argv + ["-o", str(scene_path), "--report", str(report_path)]) == 0
    scene = json.loads(scene_path.read_text())
    assert scene["schemaVersion"] == 1 and all("momentum" in p for p in scene["particles"])
    report = json.loads(report_path.read_text())
    assert report["storage"]["precision"] == "float16"
    assert 0 < report["storage"]["addedRelativeL2"] < 0.1
    raw = 48 * 48 * 2 * 4
    assert abs(report["bytes"]["jetz"] - raw / 20) <= 0.05 * raw / 20


def test_ratio_refuses_options_that_fix_the_count(tmp_path, capsys):
    field = _plume_file(tmp_path)
    out = str(tmp_path / "fit.jetz")
    assert main(["project", str(field), "--ratio", "10", "--particles", "50", "-o", out]) == 2
    assert "--ratio chooses the layout and the particle count: drop --particles" in (
        capsys.readouterr().err
    )
    assert main(["project", str(field), "--ratio", "0.5", "-o", out]) == 2
    assert "--ratio must be > 1" in capsys.readouterr().err
