"""Bodies of ``/api/exports`` and ``/api/jobs``."""

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject
from app.core.number_limits import Coordinate

FormatName = Literal["npz", "fga", "vf", "vdb", "vti", "csv", "json", "obj", "ply"]
PresetName = Literal["identity", "unreal", "unity", "houdini", "blender"]
VtiArray = Literal["speed", "vorticity", "divergence"]
JobStatus = Literal["queued", "running", "done", "failed", "cancelled"]


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class BoundsIn(_CamelModel):
    """A box: ``min`` and ``max`` with d entries each."""

    min: list[Coordinate] = Field(min_length=2, max_length=3)
    max: list[Coordinate] = Field(min_length=2, max_length=3)


class ExportCreate(_CamelModel):
    """What to export: a scene, a format and, for grids, the resolution (and optionally bounds)."""

    scene: JsonObject = Field(description="Scene document (shared/schema), solved before sampling.")
    format: FormatName = Field(
        description="npz, fga (Unreal), vf (Unity), vdb (OpenVDB), vti (VTK); "
        "csv/json: particle point list; obj/ply: streamlines as guide curves."
    )
    resolution: list[int] | None = Field(
        default=None,
        min_length=2,
        max_length=3,
        description="Samples per axis (grid formats): [NX, NY] or [NX, NY, NZ].",
    )
    bounds: BoundsIn | None = Field(
        default=None, description="Box to sample; default the scene's bounds."
    )
    preset: PresetName = Field(
        default="identity", description="Host axes; identity keeps ours (Y-up, right-handed)."
    )
    normalize: bool = Field(
        default=False, description="Scale the field so that max |u| = 1 (the scale is reported)."
    )
    vti_arrays: list[VtiArray] = Field(default_factory=list, description="Extra VTI point arrays.")
    vti_encoding: Literal["binary", "appended"] = "binary"


class FormatPublic(_CamelModel):
    """One export format and whether this server can write it."""

    id: str
    extension: str
    label: str
    kind: Literal["grid", "particles", "lines"]
    needs3d: bool
    max_size: int | None
    media_type: str
    available: bool
    reason: str
    notes: str


class AxisPresetPublic(_CamelModel):
    """A host axis preset."""

    id: str
    description: str
    up_axis: str
    handedness: str
    units: str
    grid_name: str
    length_scale: float
    axis_map: list[str] = Field(
        description="Host x, y, z as signed axes of ours, e.g. ['x', '-z', 'y']."
    )


class VdbPublic(_CamelModel):
    available: bool
    reason: str


class FormatsPublic(_CamelModel):
    """Everything the Export dialog needs to offer choices."""

    formats: list[FormatPublic]
    presets: list[AxisPresetPublic]
    vdb: VdbPublic
    job_threshold_voxels: int = Field(description="Grids with more voxels run as background jobs.")
    max_voxels: int
    max_resolution: int


class JobPublic(_CamelModel):
    """A background job: status, progress in [0, 1], ETA in seconds, report or error when final."""

    id: str
    kind: str
    status: JobStatus
    progress: float
    eta_seconds: float | None
    elapsed_seconds: float
    report: dict[str, Any] | None
    error: str | None
    filename: str | None
    cancel_requested: bool
    result_url: str | None = Field(
        default=None, description="Where to GET the file once the job is done."
    )
