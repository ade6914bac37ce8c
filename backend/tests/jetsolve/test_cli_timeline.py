"""``jetsolve sample --frames`` of a scene with keyframes: the frames follow its timeline."""

import json

import numpy as np

from jetsolve.cli import main
from jetsolve.formats.npz import read_npz


def _keyed_wind(loop: bool) -> dict:
    def key(time, momentum):
        state = {"id": "w", "position": [0, 0], "momentum": momentum, "sigma": 100.0}
        return {"time": time, "particles": [state]}

    return {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "particles": [
            {"id": "w", "position": [0, 0], "sigma": 100.0, "order": 0, "momentum": [1.0, 0.0]}
        ],
        "elements": [],
        "timeline": {
            "interpolation": "linear",
            "loop": loop,
            "keys": [key(0.0, [1.0, 0.0]), key(1.0, [0.0, 1.0])],
        },
    }


def _sample(tmp_path, doc, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    argv = ["sample", str(path), "--res", "4", "4", "--frames", "1-7", "--fps", "4"]
    assert main(argv + ["-o", str(tmp_path / f"{name}_#.npz")]) == 0
    return [read_npz(tmp_path / f"{name}_{k}.npz").velocity.mean(axis=(0, 1)) for k in range(1, 8)]


def test_frames_follow_the_keys_and_a_loop_starts_again(tmp_path):
    held = _sample(tmp_path, _keyed_wind(False), "held")
    for k, t in enumerate(np.arange(7) / 4):
        s = min(t, 1.0)
        assert np.allclose(held[k], [1 - s, s], atol=1e-3), (k, held[k])
    looped = _sample(tmp_path, _keyed_wind(True), "looped")
    assert np.allclose(looped[4], held[4], atol=1e-3)  # t = 1: the last key itself
    assert np.allclose(looped[5], held[1], atol=1e-3)  # t = 1.25 wraps to 0.25
    assert np.allclose(looped[6], held[2], atol=1e-3)


def test_a_bad_timeline_is_refused_naming_the_field(tmp_path, capsys):
    doc = _keyed_wind(False)
    doc["timeline"]["keys"][1]["time"] = 0.0
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    argv = ["sample", str(path), "--res", "4", "4", "--frames", "1-2"]
    assert main(argv + ["-o", str(tmp_path / "b_#.npz")]) != 0
    assert "/timeline/keys/1/time" in capsys.readouterr().err
