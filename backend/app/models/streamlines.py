"""Bodies of ``/api/streamlines``."""

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject

DEFAULT_MAX_LINES = 200


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class StreamlinesRequest(_CamelModel):
    """A scene document (JSON Schema ``shared/schema``, version 1) and how to trace it."""

    scene: JsonObject = Field(
        description="Scene document; validated by jetsolve against the shared JSON Schema.",
        examples=[
            {
                "schemaVersion": 1,
                "dim": 2,
                "kernel": {"a": 1.0},
                "bounds": {"min": [-1, -1], "max": [1, 1]},
                "particles": [{"position": [0, 0], "sigma": 0.3, "order": 0, "momentum": [1, 0]}],
                "elements": [],
            }
        ],
    )
    max_lines: int | None = Field(
        default=None,
        ge=1,
        description=f"Most lines to trace; default {DEFAULT_MAX_LINES} "
        "(or the server's limit if lower).",
    )
    seed: int = Field(default=0, ge=0, description="Seed for the placement of line seeds.")
    field: Literal["exact", "grid"] = Field(
        default="exact",
        description='What the lines follow: "exact" particle sums, or "grid": the B-spline grid '
        "sample the live session's full pass traces (faster; see shared/schema/session-binary.md).",
    )


class PolylinePublic(BaseModel):
    """One streamline: ``points`` has shape (k, d), ``speeds`` has shape (k,)."""

    points: list[list[float]]
    speeds: list[float]


class StreamlinesPublic(BaseModel):
    """Traced streamlines, solver warnings and, when targets were solved, the solve report."""

    lines: list[PolylinePublic]
    warnings: list[str]
    solve: dict[str, Any] | None
