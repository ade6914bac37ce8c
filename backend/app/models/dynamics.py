"""Bodies of ``/api/dynamics`` (a run of the particles' motion) and ``/api/sequences`` (a frame
range of a moving field, written as a job)."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject
from app.models.exports import BoundsIn, PresetName

#: Most RK4 steps of one run (frames = steps + 1).
MAX_STEPS = 2000
#: Longest simulated time of one run, in the scene's time units.
MAX_DURATION = 1e6
#: Most frames of one sequence export.
MAX_SEQUENCE_FRAMES = 1000
#: Most steps between two frames of a simulated sequence.
MAX_STEPS_PER_FRAME = 16


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class DynamicsCreate(_CamelModel):
    """Run the Hamiltonian dynamics of a scene's solved particles (one shared sigma)."""

    scene: JsonObject = Field(description="Scene document (shared/schema), solved first.")
    duration: float = Field(
        gt=0, le=MAX_DURATION, allow_inf_nan=False, description="Time to run (the flow's units)."
    )
    steps: int = Field(ge=1, le=MAX_STEPS, description="RK4 steps; every step is a frame.")
    blend: float = Field(
        default=0.0,
        ge=0,
        le=1,
        allow_inf_nan=False,
        description="Pull of the momenta toward the designed ones after each step (0: free).",
    )
    include_q: bool = Field(
        default=False,
        description="Also answer each particle's Jacobian Q per frame (as large again as mu).",
    )


class EnergyPublic(_CamelModel):
    start: float
    end: float
    relative_drift: float


class DynamicsPublic(_CamelModel):
    """Every frame of the run: F = steps + 1, the designed state first."""

    t: list[float] = Field(description="(F,) times.")
    q: list[list[list[float]]] = Field(description="(F, n, d) positions.")
    p: list[list[list[float]]] = Field(description="(F, n, d) momenta.")
    mu: list[list[list[list[float]]]] = Field(description="(F, n, d, d) matrix momenta.")
    Q: list[list[list[list[float]]]] | None = Field(
        default=None,
        alias="Q",  # the camel-case generator would lower it onto q
        description="(F, n, d, d) each particle's Jacobian (Q' = grad u Q, Q(0) = I); "
        "only when includeQ is asked.",
    )
    energy: list[float] = Field(description="(F,) the Hamiltonian at each frame.")
    sigma: float
    a: float
    blend: float
    energy_summary: EnergyPublic
    warnings: list[str]


class SequenceCreate(_CamelModel):
    """A frame range of the scene's moving field, sampled and written frame by frame (a job)."""

    scene: JsonObject = Field(description="Scene document (shared/schema), solved first.")
    format: Literal["npz", "fga", "vf", "vdb", "vti"] = Field(description="Format of each frame.")
    resolution: list[int] = Field(
        min_length=2, max_length=3, description="Samples per axis: [NX, NY] or [NX, NY, NZ]."
    )
    bounds: BoundsIn | None = Field(default=None, description="Box; default the scene's bounds.")
    preset: PresetName = "identity"
    first: int = Field(default=1, ge=0, le=99_999, description="First frame number.")
    last: int = Field(default=24, ge=0, le=99_999, description="Last frame number.")
    fps: float = Field(default=24.0, gt=0, le=1000, allow_inf_nan=False)
    motion: Literal["timeline", "dynamics"] = Field(
        default="timeline",
        description="timeline: the scene's keyframes (a scene without them stays still); "
        "dynamics: the solved particles moved by their Hamiltonian motion from the first frame.",
    )
    steps_per_frame: int = Field(
        default=4, ge=1, le=MAX_STEPS_PER_FRAME, description="RK4 steps between frames (dynamics)."
    )
    blend: float = Field(default=0.0, ge=0, le=1, allow_inf_nan=False)
    packaging: Literal["zip", "stack"] = Field(
        default="zip",
        description="zip: name_0001.ext ... in one zip; stack: one NPZ whose velocity has a time "
        "axis first (format npz only).",
    )
