"""Scene documents and files the server (and the CLI) reads: depth and sizes checked by jetsolve.

The app hands every scene to jetsolve's checks, which refuse, at the offending path, a document
nested more than 64 levels (before any copy), numbers past 1e12 outside ``meta``, lengths
below 1e-12 and helices of more than 1000 turns (their frames are sampled per turn).
"""

from pathlib import Path

import pytest

from jetsolve import SceneError, migrate, parse_scene, read_scene_file, validate_scene
from jetsolve.scene import checks, document

from .input_helpers import deep_meta_scene_text, nested
from .presets_helpers import make_scene

TOO_DEEP = "/meta" + "/a" * (checks.MAX_DEPTH - 1)


def write_deep_scene(path: Path, levels: int) -> Path:
    path.write_text(deep_meta_scene_text(levels))
    return path


def test_a_scene_file_too_deep_is_refused_at_its_path(tmp_path: Path) -> None:
    with pytest.raises(SceneError) as refused:
        read_scene_file(write_deep_scene(tmp_path / "deep.json", 200))
    assert refused.value.path == TOO_DEEP
    assert refused.value.message == f"nested deeper than {checks.MAX_DEPTH} levels"


def test_a_scene_file_too_deep_for_json_names_the_limit(tmp_path: Path) -> None:
    with pytest.raises(SceneError) as refused:
        read_scene_file(write_deep_scene(tmp_path / "deeper.json", 5000))
    assert f"at most {checks.MAX_DEPTH} levels" in refused.value.message


def test_a_scene_file_at_the_limit_reads_and_parses(tmp_path: Path) -> None:
    doc = read_scene_file(write_deep_scene(tmp_path / "ok.json", checks.MAX_DEPTH - 1))
    assert parse_scene(doc).meta == nested(checks.MAX_DEPTH - 1)


@pytest.mark.parametrize("levels", [checks.MAX_DEPTH, 900])
def test_a_document_too_deep_is_refused_by_validation(levels: int) -> None:
    doc = {**make_scene(), "meta": nested(levels)}
    with pytest.raises(SceneError) as refused:
        parse_scene(doc)
    assert refused.value.path == TOO_DEEP


def test_an_older_document_is_checked_before_it_is_copied(monkeypatch) -> None:
    monkeypatch.setitem(document.MIGRATIONS, 0, lambda doc: doc)
    old = {**make_scene(), "schemaVersion": 0, "meta": nested(5000)}  # deepcopy: RecursionError
    with pytest.raises(SceneError) as refused:
        migrate(old)
    assert refused.value.path == TOO_DEEP


def element_scene(element: dict, dim: int = 2) -> dict:
    scene = make_scene() if dim == 2 else {**make_scene(), "dim": 3}
    if dim == 3:
        scene["bounds"] = {"min": [-1, -1, -1], "max": [1, 1, 1]}
    return {**scene, "particles": [], "elements": [{"id": "e", **element}]}


@pytest.mark.parametrize(
    ("element", "dim", "path"),
    [
        (
            {"type": "poisson", "sigma": 0.3, "min": [-1, -1], "max": [1, 1], "radius": 1e-300},
            2,
            "/elements/0/radius",
        ),
        (
            {"type": "circle", "sigma": {"values": [0.3, 1e-13]}, "center": [0, 0], "radius": 1},
            2,
            "/elements/0/sigma/values/1",
        ),
        (
            {
                "type": "curve",
                "sigma": 0.3,
                "controlPoints": [[0, 0], [1, 0]],
                "sampling": {"spacing": 1e-300},
            },
            2,
            "/elements/0/sampling/spacing",
        ),
        (
            {"type": "helix", "sigma": 0.3, "center": [0, 0, 0], "radius": 0.5, "pitch": 0.1}
            | {"turns": 1e5},
            3,
            "/elements/0/turns",
        ),
        (
            {"type": "grid", "sigma": 0.3, "min": [-1, -1], "max": [1, 1e13], "velocity": [1, 0]},
            2,
            "/elements/0/max/1",
        ),
        (
            {"type": "grid", "sigma": 0.3, "min": [0, 0], "max": [1, 1e-300], "velocity": [1, 0]},
            2,
            "/elements/0/max/1",
        ),
    ],
    ids=["poisson radius", "sigma profile", "spacing", "helix turns", "grid box", "thin grid"],
)
def test_element_sizes_are_bounded(element: dict, dim: int, path: str) -> None:
    with pytest.raises(SceneError) as refused:
        validate_scene(element_scene(element, dim))
    assert refused.value.path == path


def test_meta_and_seeds_are_free() -> None:
    poisson = {"type": "poisson", "sigma": 0.3, "min": [-1, -1], "max": [1, 1], "radius": 0.5}
    scene = element_scene(poisson | {"seed": 2**70, "velocity": [1, 0]})
    validate_scene({**scene, "meta": {"createdMs": 1.7e15, "big": 10**30}})
