"""The solve message's JSON text: equal to json.dumps, reusing unchanged particles' text."""

import json
import math

import pytest

from app.models.session import solve_message
from app.session.solve_text import SolveTextEncoder


def _particles(shift: float = 0.0) -> list:
    return [
        {
            "position": [0.1 + shift, -2.5, 1e-300],
            "sigma": 0.6,
            "order": 1,
            "momentum": [1.0, 2.0, 3.0],
            "mu": [[0.0, 1.5, -2.25], [1e20, 0.1, 0.2], [0.3, 0.4, -0.7]],
            "id": "a",
        },
        {
            "position": [1.0, 2.0, 3.0],
            "sigma": 0.25,
            "order": 0,
            "momentum": [-1.0, 0.5, 0.125],
            "element": "e1",
        },
        {"position": [4.0, 5.0], "sigma": 1.0, "order": 0, "momentum": [0.0, 1.0]},
    ]


def _report() -> dict:
    return {
        "particles": 3,
        "constrained": 1,
        "free": 2,
        "maxDivergence": 1.5e-12,
        "warnings": ['w "quoted"'],
        "residual": 2e-9,
        "removedTrace": [{"source": "/particles/0", "trace": 0.5}],
    }


def test_text_is_json_dumps_of_the_message_again_and_again():
    encoder = SolveTextEncoder()
    for revision, shift in enumerate([0.0, 0.0, 0.5, 0.5, 0.25]):
        message = solve_message(revision, _particles(shift), _report())
        assert encoder.encode(message) == json.dumps(message)


def test_a_changed_particle_gets_new_text_and_the_cache_holds_one_message():
    encoder = SolveTextEncoder()
    encoder.encode(solve_message(1, _particles(0.0), _report()))
    moved = solve_message(2, _particles(1.0), _report())
    text = encoder.encode(moved)
    assert json.loads(text)["particles"] == moved["particles"]
    assert len(encoder._texts) == 3  # the last message's particles only


def test_non_finite_numbers_raise_value_error():
    encoder = SolveTextEncoder()
    particles = _particles()
    particles[1]["momentum"][0] = math.nan
    with pytest.raises(ValueError):
        encoder.encode(solve_message(1, particles, _report()))
    report = _report()
    report["residual"] = math.inf
    with pytest.raises(ValueError):
        encoder.encode(solve_message(2, _particles(), report))


def test_other_messages_are_plain_json_dumps():
    message = {"type": "done", "revision": 3, "lines": 2}
    assert SolveTextEncoder().encode(message) == json.dumps(message)
