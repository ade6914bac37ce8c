"""``jetsolve project --warm-start`` and the solver options of the project command."""

import json

import numpy as np

from jetsolve.cli import main
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity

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
