"""Helpers of the session tests: read a revision's messages, the shared schema and examples."""

import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from jsonschema import Draft202012Validator
from referencing import Registry, Resource
from starlette.testclient import WebSocketTestSession

from app.core.settings import REPO_ROOT
from app.session.binary import DecodedBatch, decode_batch

SCHEMA_DIR: Path = REPO_ROOT / "shared" / "schema"
EXAMPLES: Path = SCHEMA_DIR / "examples" / "session"


@lru_cache(maxsize=1)
def session_validator() -> Draft202012Validator:
    """Validator of session.schema.json, with scene.schema.json resolvable by its $id."""
    scene = json.loads((SCHEMA_DIR / "scene.schema.json").read_text())
    session = json.loads((SCHEMA_DIR / "session.schema.json").read_text())
    registry = Registry().with_resources(
        [(s["$id"], Resource.from_contents(s)) for s in (scene, session)]
    )
    return Draft202012Validator(session, registry=registry)


@dataclass
class Received:
    """Everything received until a terminal message, in order.

    ``events`` lists ``("json", type, revision)`` and ``("bin", pass, revision)``.
    """

    events: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    batches: list[DecodedBatch] = field(default_factory=list)

    def of(self, revision: int) -> list:
        return [e for e in self.events if e[2] == revision]

    def done(self, revision: int) -> dict | None:
        return next(
            (m for m in self.messages if m["type"] == "done" and m["revision"] == revision), None
        )

    def full_lines(self, revision: int) -> list:
        return [
            line
            for b in self.batches
            if b.revision == revision and b.kind == "full"
            for line in b.lines
        ]


def receive_until(
    ws: WebSocketTestSession, revision: int, into: Received | None = None
) -> Received:
    """Read messages until ``done`` or ``error`` of ``revision``; each is checked by the schema."""
    got = into if into is not None else Received()
    validator = session_validator()
    while True:
        message = ws.receive()
        if message.get("bytes") is not None:
            batch = decode_batch(message["bytes"])
            got.batches.append(batch)
            got.events.append(("bin", batch.kind, batch.revision))
            continue
        body = json.loads(message["text"])
        validator.validate(body)
        got.messages.append(body)
        got.events.append(("json", body["type"], body["revision"]))
        if body["type"] in ("done", "error") and body["revision"] == revision:
            return got


def scene_message(revision: int, scene: dict, **settings) -> dict:
    body = {"type": "scene", "revision": revision, "scene": scene}
    if settings:
        body["settings"] = settings
    return body
