"""Messages of the live session ``/api/session`` (``shared/schema/session.schema.json``).

The client sends :class:`SceneMessage`; the server answers with the dicts built by
the helpers below (``solve``, ``done``, ``error``) and binary batches
(``app.session.binary``).
"""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject
from app.models.streamlines import DEFAULT_MAX_LINES

REVISION_MAX = 2**32 - 1


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class SessionSettings(_CamelModel):
    """How to trace a revision; every field is optional."""

    max_lines: int | None = Field(
        default=None,
        ge=1,
        description=f"Most lines of the full pass; default {DEFAULT_MAX_LINES} "
        "or the server's limit if lower.",
    )
    density: float = Field(
        default=24.0, ge=2.0, le=400.0, description="2D line separation = extent / density."
    )
    seed: int = Field(default=0, ge=0, description="Seed for the placement of line seeds.")
    max_steps: int | None = Field(default=None, ge=1, description="Most steps per line direction.")
    coarse_lines: int | None = Field(
        default=None, ge=0, description="Lines of the coarse pass (0: none)."
    )


class SceneMessage(_CamelModel):
    """Trace this scene now.

    ``{"type": "scene", "revision", "scene", "settings"?, "interactive"?}``
    """

    type: Literal["scene"]
    revision: int = Field(ge=0, le=REVISION_MAX)
    scene: JsonObject
    settings: SessionSettings = Field(default_factory=SessionSettings)
    interactive: bool = Field(
        default=False,
        strict=True,
        description="One step of a gesture in progress (a drag): newer revisions are coming. "
        "The server sends the solve and the coarse pass at once and holds the full pass back a "
        "moment after the coarse batch, skipping it when a newer revision arrives meanwhile "
        "(no coarse batch: nothing held).",
    )


def solve_message(revision: int, particles: list, report: dict) -> dict:
    """The solve result: solved particles (all free) and the solve report."""
    return {"type": "solve", "revision": revision, "particles": particles, "report": report}


def done_message(
    revision: int, *, lines: int, coarse_lines: int, batches: int, elapsed_ms: float, dropped: int
) -> dict:
    """The end of a revision.

    Full-pass line count, batches sent, time since receipt, revisions dropped so far.
    """
    return {
        "type": "done",
        "revision": revision,
        "lines": lines,
        "coarseLines": coarse_lines,
        "batches": batches,
        "elapsedMs": round(elapsed_ms, 3),
        "dropped": dropped,
    }


def error_message(revision: int | None, path: str, message: str) -> dict:
    """An error the UI can show; ``path`` is a JSON pointer into the client's message."""
    return {"type": "error", "revision": revision, "path": path, "message": message}
