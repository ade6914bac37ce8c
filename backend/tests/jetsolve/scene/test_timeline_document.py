"""A scene's timeline: refusals located at their field, parsing into a Timeline, round trips."""

import copy
import json

import numpy as np
import pytest

from jetsolve.errors import SceneError
from jetsolve.scene.checks import SCHEMA_PATH
from jetsolve.scene.document import parse_scene, scene_to_dict, validate_scene
from jetsolve.scene.timeline import parse_timeline

EXAMPLE = SCHEMA_PATH.parent / "examples" / "valid" / "timeline_2d.json"


def _doc():
    return json.loads(EXAMPLE.read_text())


def _error(doc) -> SceneError:
    with pytest.raises(SceneError) as info:
        validate_scene(doc)
    return info.value


def test_the_timeline_parses_and_passes_through_every_key():
    doc = _doc()
    timeline = parse_timeline(doc)
    assert timeline.interpolation == "bezier" and timeline.loop
    assert timeline.keys[0].ids == ("eddy", "gust")
    for key in doc["timeline"]["keys"]:
        state = timeline.state_at(key["time"])
        for raw in key["particles"]:
            i = timeline.keys[0].ids.index(raw["id"])
            assert np.array_equal(state["positions"][i], raw["position"])
            assert np.array_equal(state["momenta"][i], raw["momentum"])
            assert state["sigma"][i] == raw["sigma"]
            assert np.array_equal(state["mu"][i], raw.get("mu", np.zeros((2, 2))))


def test_a_looping_timeline_wraps_and_a_plain_one_holds():
    doc = _doc()
    looping = parse_timeline(doc)
    assert looping.wrapped(2.5) == pytest.approx(0.5)
    assert np.allclose(looping.field_at(2.25).positions, looping.field_at(0.25).positions)
    doc["timeline"]["loop"] = False
    doc["timeline"]["interpolation"] = "linear"
    held = parse_timeline(doc)
    assert held.wrapped(2.5) == 2.5
    assert np.array_equal(held.field_at(3.0).positions, held.field_at(2.0).positions)
    gust = held.keys[0].ids.index("gust")
    assert np.allclose(held.state_at(0.5)["positions"][gust], [-0.5, 0.25])


def test_scenes_without_a_timeline_stay_still_and_valid():
    doc = _doc()
    del doc["timeline"]
    validate_scene(doc)
    assert parse_timeline(doc) is None and parse_scene(doc).timeline is None
    assert "timeline" not in scene_to_dict(parse_scene(doc))


def test_the_timeline_survives_a_round_trip():
    doc = _doc()
    assert scene_to_dict(parse_scene(doc))["timeline"] == doc["timeline"]


def _mutated(edit):
    doc = _doc()
    edit(doc["timeline"])
    return doc


def _keys(t):
    return t["keys"]


@pytest.mark.parametrize(
    ("edit", "path", "words"),
    [
        (lambda t: t.update(interpolation="cubic"), "/timeline/interpolation", "cubic"),
        (lambda t: t.update(loop="yes"), "/timeline/loop", "boolean"),
        (lambda t: t.update(keys=[]), "/timeline/keys", ""),
        (lambda t: _keys(t)[1].pop("time"), "/timeline/keys/1/time", "time"),
        (lambda t: _keys(t)[1].update(speed=1), "/timeline/keys/1/speed", "speed"),
        (
            lambda t: _keys(t)[2]["particles"][0].update(sigma=0),
            "/timeline/keys/2/particles/0/sigma",
            "0",
        ),
        (
            lambda t: _keys(t)[0]["particles"][1].pop("momentum"),
            "/timeline/keys/0/particles/1/momentum",
            "momentum",
        ),
        (
            lambda t: _keys(t)[1]["particles"][0].update(position=[1, 2, 3]),
            "/timeline/keys/1/particles/0/position",
            "2D scene needs 2",
        ),
        (
            lambda t: _keys(t)[0]["particles"][1].update(mu=[[0, 1, 0], [1, 0, 0], [0, 0, 0]]),
            "/timeline/keys/0/particles/1/mu",
            "expected 2x2",
        ),
        (
            lambda t: _keys(t)[2].update(time=1.0),
            "/timeline/keys/2/time",
            "two keys at time 1.0",
        ),
        (
            lambda t: _keys(t)[1]["particles"][1].update(id="eddy"),
            "/timeline/keys/1/particles/1/id",
            'duplicate particle id "eddy"',
        ),
        (
            lambda t: _keys(t)[2]["particles"].pop(1),
            "/timeline/keys/2/particles",
            'no state for particle "eddy"',
        ),
        (
            lambda t: _keys(t)[1]["particles"].append(
                copy.deepcopy(_keys(t)[1]["particles"][0]) | {"id": "extra"}
            ),
            "/timeline/keys/1/particles/2/id",
            'particle "extra" is not in /timeline/keys/0',
        ),
    ],
)
def test_refusals_name_the_field(edit, path, words):
    error = _error(_mutated(edit))
    assert error.path == path, str(error)
    assert words in error.message
