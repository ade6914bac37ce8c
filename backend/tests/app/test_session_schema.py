"""The session's JSON Schema against the shared example messages."""

import json

import pytest

from .session_helpers import EXAMPLES, session_validator

VALID = sorted(p for p in EXAMPLES.glob("*.json") if not p.with_suffix(".bin").exists())
INVALID = sorted((EXAMPLES / "invalid").glob("*.json"))


def test_there_are_examples_of_every_message_type() -> None:
    types = {json.loads(p.read_text())["type"] for p in VALID}
    assert types == {"scene", "solve", "done", "error"}
    assert len(INVALID) >= 3


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.name)
def test_valid_example_is_accepted(path) -> None:
    assert list(session_validator().iter_errors(json.loads(path.read_text()))) == []


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.name)
def test_invalid_example_is_rejected(path) -> None:
    assert not session_validator().is_valid(json.loads(path.read_text()))


def test_scene_message_checks_the_scene_document_itself() -> None:
    message = json.loads((EXAMPLES / "scene.json").read_text())
    message["scene"]["particles"][1]["sigma"] = 0
    assert not session_validator().is_valid(message)
