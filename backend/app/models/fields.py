"""Bodies of ``/api/fields``: an imported velocity grid's preview, and images of its slices."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

AxisName = Literal["x", "y", "z"]
#: The field file formats ``/api/fields`` and ``/api/projections`` read.
FieldFormat = Literal["npz", "vti", "vdb", "fga", "vf"]


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class ScalarImagePublic(_CamelModel):
    """A small image of one scalar, quantised to 8 bits.

    ``levels[iv * width + iu]`` is the value at in-plane sample (iu, iv), row
    ``iv = 0`` at the low end of the vertical axis; value = ``min + level / 255 * (max - min)``.
    """

    width: int
    height: int
    min: float
    max: float
    symmetric: bool = Field(
        description="Signed quantity: the range is [-m, m] so that 0 sits mid-scale."
    )
    levels: list[int]


class SliceLinePublic(_CamelModel):
    """A streamline in the slice's (u, v) coordinates."""

    points: list[list[float]]


class SlicePublic(_CamelModel):
    """One slice of a field: where it lies, its speed and divergence, and preview streamlines."""

    axis: AxisName = Field(description="Axis across the slice (2D fields: z, their own plane).")
    index: int = Field(description="Sample index along the axis.")
    count: int = Field(description="Samples along the axis (1 for 2D fields).")
    coordinate: float = Field(
        description="World coordinate of the slice along the axis (0 for 2D)."
    )
    u_axis: AxisName
    v_axis: AxisName
    u_range: list[float] = Field(description="[min, max] of the box along u.")
    v_range: list[float]
    speed: ScalarImagePublic
    divergence: ScalarImagePublic = Field(
        description="Finite-difference div u on the slice (signed)."
    )
    streamlines: list[SliceLinePublic] = Field(
        description="Traced on the grid by (tri)linear interpolation; "
        "3D: of the in-plane velocity on the slice."
    )


class DivergencePublic(_CamelModel):
    """|div u| of the imported grid by central finite differences (what the fit removes)."""

    fd_max: float
    fd_mean: float
    relative: float = Field(
        description="fdMax * min(h) / max|u|: 1 means a sink/source as strong as the flow."
    )


class ScalarPublic(_CamelModel):
    """A scalar of an imported frame (density, temperature, ...): its name and range."""

    name: str
    min: float
    max: float


class FieldPublic(_CamelModel):
    """An imported field kept for preview and projection (``POST /api/projections?field=<id>``)."""

    id: str
    format: str
    name: str
    dim: int
    resolution: list[int]
    bounds_min: list[float]
    bounds_max: list[float]
    spacing: list[float]
    max_speed: float
    mean_speed: float
    divergence: DivergencePublic
    bytes: int = Field(description="Bytes of the samples as kept (float64).")
    expires_in_seconds: float = Field(description="Dropped this long after its last use.")
    slice: SlicePublic = Field(description="The default slice (3D: the middle z slice).")
    warnings: list[str] = Field(
        default_factory=list, description="What the user should know before fitting it."
    )
    scalars: list[ScalarPublic] = Field(
        default_factory=list,
        description="A frame's scalars (NPZ, VTI, VDB), kept for POST /api/deformations.",
    )
    has_velocity: bool = Field(
        default=True,
        description="False for a frame of scalars alone: its preview is of a zero velocity "
        "and it cannot be projected.",
    )
