"""JSON text of the session's ``solve`` message, reusing the text of particles that did not change.

A drag moves one particle per edit, yet every ``solve`` message lists them all, and
``json.dumps`` spends microseconds per float, and a 200-particle 3D message holds 3000
floats: milliseconds on the way to the first batch.
:class:`SolveTextEncoder` keeps the text of each particle of the previous message,
keyed by its values, and encodes only the particles it has not seen.

The text equals ``json.dumps(message)`` except that particles equal as numbers share
a text: a -0.0 may be written as the 0.0 of an earlier message (the keys compare
numbers; every solved particle has float arrays and sigma and an int order, so an int
never meets an equal float).
"""

from __future__ import annotations

import json

#: The keys of a solve message, in the order ``app.models.session.solve_message`` writes them.
SOLVE_KEYS = ("type", "revision", "particles", "report")


def _key(particle: dict) -> tuple:
    """Hashable value of a solved particle: its keys, then its values (lists as tuples)."""
    out = [tuple(particle)]
    for value in particle.values():
        if type(value) is list:
            value = tuple(map(tuple, value)) if value and type(value[0]) is list else tuple(value)
        out.append(value)
    return tuple(out)


class SolveTextEncoder:
    """Encodes the ``solve`` messages of one session, remembering the last message's particles.

    Not thread-safe: a session runs one job at a time.
    """

    def __init__(self) -> None:
        self._texts: dict[tuple, str] = {}

    def encode(self, message: dict) -> str:
        """The JSON text of ``message``; ValueError when it holds a non-finite number."""
        if tuple(message) != SOLVE_KEYS:
            return json.dumps(message, allow_nan=False)
        known = self._texts
        texts: dict[tuple, str] = {}
        parts = []
        for particle in message["particles"]:
            key = _key(particle)
            text = texts.get(key) or known.get(key) or json.dumps(particle, allow_nan=False)
            texts[key] = text
            parts.append(text)
        self._texts = texts  # this message's particles only: memory of one message
        return (
            '{"type": '
            + json.dumps(message["type"])
            + ', "revision": '
            + json.dumps(message["revision"])
            + ', "particles": ['
            + ", ".join(parts)
            + '], "report": '
            + json.dumps(message["report"], allow_nan=False)
            + "}"
        )
