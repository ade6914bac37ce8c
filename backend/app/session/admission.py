"""What a session message must pass before it becomes a job: JSON, the model, the limits.

Shared by the server process (small messages) and the heavy-work process (large ones,
``app.session.heavy_worker``), so both refuse the same messages with the same answers.
"""

from __future__ import annotations

import json
from typing import Any

import orjson
from pydantic import ValidationError

from app.core.errors import json_pointer, validation_problem
from app.core.json_limits import depth_message, first_too_deep_in_text
from app.core.limits import particle_count_problem
from app.core.settings import Settings
from app.models.session import REVISION_MAX, SceneMessage
from app.models.streamlines import DEFAULT_MAX_LINES
from jetsolve import PreviewSettings

INVALID_JSON = "message is not valid JSON"
NOT_AN_OBJECT = "message must be a JSON object"
BINARY_REFUSED = "binary messages are not accepted; send JSON text"
#: The field the full pass follows: the B-spline grid sample (faster than the exact sums).
SESSION_FIELD = "grid"
#: How long an interactive revision's full pass waits for a newer revision after its coarse
#: batch. A paced client sends the next drag step as the coarse batch arrives (a few ms later),
#: and a pointer that stops gets its full set this much later. Skipping the full passes a drag
#: would cancel anyway roughly halves the server's share of a core and doubles the revisions
#: shown (bench/README.md, "Dragging in the browser").
INTERACTIVE_HOLD_S = 0.1


class SessionError(Exception):
    """A message the session refuses: answered as an error, the session goes on.

    ``supersedes``: the message carried a usable, newer revision, so it is the newest edit
    even though refused (the older work is stale all the same).
    """

    def __init__(
        self, revision: int | None, path: str, message: str, supersedes: bool = False
    ) -> None:
        super().__init__(message)
        self.revision = revision
        self.path = path
        self.message = message
        self.supersedes = supersedes


def parse(text: str) -> Any:
    """The message's value, read by orjson (several times faster than json on a big edit).

    What orjson refuses, json may still read (NaN and Infinity literals, integers past 64
    bits): those messages get json's value, so the scene checks name the offending path.
    Raises ValueError when neither reads it, RecursionError when it nests too deeply for json
    (orjson stops at 1024 levels); the scene's own depth is checked by its model.
    """
    try:
        return orjson.loads(text)
    except orjson.JSONDecodeError:
        return json.loads(text)


def read_value(text: str) -> dict:
    """The message's JSON object, or a SessionError."""
    try:
        raw = parse(text)
    except ValueError:
        raise SessionError(None, "", INVALID_JSON) from None
    except RecursionError:  # deeper than json reads: the text says where
        path = json_pointer(first_too_deep_in_text(text) or ())
        raise SessionError(None, path, depth_message(path)) from None
    if not isinstance(raw, dict):
        raise SessionError(None, "", NOT_AN_OBJECT)
    return raw


def revision_of(raw: Any) -> int | None:
    """The message's revision when usable (an integer in [0, 2**32 - 1]), else None."""
    value = raw.get("revision") if isinstance(raw, dict) else None
    usable = isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= REVISION_MAX
    return value if usable else None


def check_newer(raw: dict, latest: int) -> int | None:
    """The message's revision; a SessionError when it is not newer than ``latest``."""
    revision = revision_of(raw)
    if revision is not None and revision <= latest:
        raise SessionError(
            revision,
            "/revision",
            f"revision must be greater than {latest}, got {revision}",
        )
    return revision


def validated(raw: dict, revision: int | None) -> SceneMessage:
    """The message model of ``raw``; a superseding SessionError naming the field."""
    try:
        return SceneMessage.model_validate(raw)
    except ValidationError as exc:
        path, message = validation_problem(exc.errors(), sources=())
        raise SessionError(revision, path, message, revision is not None) from None


def job_spec(message: SceneMessage, limits: Settings) -> dict[str, Any]:
    """Check the message against the server's limits: the job's arguments (``app.session.job``)
    but for the session's hooks (clock, receipt, flush, encoder, dropped count)."""
    asked, revision = message.settings, message.revision

    def refused(path: str, text: str) -> SessionError:
        return SessionError(revision, path, text, supersedes=True)

    problem = particle_count_problem(
        message.scene.get("particles"), limits.max_particles, limits.max_free_particles
    )
    if problem:
        raise refused("/scene/particles", problem)
    max_lines = (
        min(DEFAULT_MAX_LINES, limits.max_lines) if asked.max_lines is None else asked.max_lines
    )
    if max_lines > limits.max_lines:
        raise refused(
            "/settings/maxLines", f"maxLines must be <= {limits.max_lines}, got {max_lines}"
        )
    if asked.max_steps is not None and asked.max_steps > limits.max_steps:
        raise refused(
            "/settings/maxSteps", f"maxSteps must be <= {limits.max_steps}, got {asked.max_steps}"
        )
    coarse = limits.coarse_lines if asked.coarse_lines is None else asked.coarse_lines
    if coarse > limits.max_lines:
        raise refused(
            "/settings/coarseLines", f"coarseLines must be <= {limits.max_lines}, got {coarse}"
        )
    try:
        preview = PreviewSettings(
            max_lines=max_lines,
            density=asked.density,
            seed=asked.seed,
            max_steps=asked.max_steps if asked.max_steps is not None else limits.max_steps,
            field=SESSION_FIELD,
        )
    except ValueError as exc:
        raise refused("/settings", str(exc)) from None
    return {
        "revision": revision,
        "doc": message.scene,
        "max_particles": limits.max_particles,
        "settings": preview,
        "coarse_count": coarse,
        "batch_size": limits.session_batch_size,
        "hold_full_s": INTERACTIVE_HOLD_S if message.interactive else 0.0,
    }


def admit(text: str, latest: int, limits: Settings) -> dict[str, Any]:
    """A message's job arguments (:func:`job_spec`), or the SessionError answering it."""
    raw = read_value(text)
    revision = check_newer(raw, latest)
    return job_spec(validated(raw, revision), limits)
