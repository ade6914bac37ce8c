"""Bodies of ``/api/deformations``: a frame imported through ``/api/fields`` deformed by a
scene's flow (a job), and the synchronous preview of one slice for the editor's backdrop."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject

#: Largest |T| accepted, in the scene's time units.
MAX_TIME = 1e6
#: Most RK4 steps of a deformation job, and of a preview.
MAX_STEPS = 256
MAX_PREVIEW_STEPS = 64
#: Most pixels per side of a preview image.
MAX_PREVIEW_SIDE = 512


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class DeformationCreate(_CamelModel):
    """Deform an imported frame by the scene's flow over the edit time T (a background job)."""

    scene: JsonObject = Field(description="Scene document (shared/schema), solved first.")
    field: str = Field(
        min_length=1, max_length=64, description="Id of a field imported with POST /api/fields."
    )
    time: float = Field(
        ge=-MAX_TIME, le=MAX_TIME, allow_inf_nan=False, description="Edit time T (0: unchanged)."
    )
    steps: int = Field(default=16, ge=1, le=MAX_STEPS, description="RK4 steps along each path.")
    method: Literal["grid", "exact"] = Field(
        default="grid",
        description="grid: paths on a coarse lattice through the sampled field, interpolated "
        "and checked against exact paths; exact: every sample's own path.",
    )
    format: Literal["npz", "vti", "vdb"] | None = Field(
        default=None, description="File written; default the upload's (NPZ for FGA and VF)."
    )


class DeformationPreviewCreate(_CamelModel):
    """One scalar of an imported frame deformed on a plane of pixels, answered at once."""

    scene: JsonObject = Field(description="Scene document (shared/schema), solved first.")
    field: str = Field(
        min_length=1, max_length=64, description="Id of a field imported with POST /api/fields."
    )
    time: float = Field(
        ge=-MAX_TIME, le=MAX_TIME, allow_inf_nan=False, description="Edit time T (0: unchanged)."
    )
    steps: int = Field(default=8, ge=1, le=MAX_PREVIEW_STEPS, description="RK4 steps.")
    scalar: str | None = Field(
        default=None,
        max_length=200,
        description="The scalar shown; default density, else the frame's first.",
    )
    resolution: list[int] | None = Field(
        default=None,
        min_length=2,
        max_length=2,
        description="[width, height] of the image, each 2..512; default the frame's in-plane "
        "grid, each side capped at 256.",
    )
    axis: Literal["x", "y", "z"] | None = Field(
        default=None, description="3D: axis across the slice (default z)."
    )
    index: int | None = Field(
        default=None, ge=0, le=1 << 20, description="3D: cell index along it (default middle)."
    )


class DeformationPreviewPublic(_CamelModel):
    """``values``: base64 of width * height little-endian float32, pixel (iu, iv) at
    ``iv * width + iu``, row 0 at the low end of v."""

    scalar: str
    width: int
    height: int
    axis: Literal["x", "y", "z"]
    index: int
    coordinate: float
    u_axis: Literal["x", "y", "z"]
    v_axis: Literal["x", "y", "z"]
    u_range: list[float]
    v_range: list[float]
    min: float = Field(description="Smallest of the values.")
    max: float = Field(description="Largest of the values.")
    values: str
    time: float
    steps: int
    max_displacement: float = Field(description="Largest distance from a pixel to its preimage.")
