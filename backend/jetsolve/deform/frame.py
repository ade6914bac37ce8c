"""Deform a simulation frame by a flow: scalars carried along, velocity pushed forward.

For each output sample x the flow runs backward over the edit time T to the preimage y, with
the Jacobian B = dy/dx of that backward map. Then (thesis 7.1-7.2, algorithms 7-10):

- every scalar (density, temperature, a level set) is carried: s_out(x) = s_in(y);
- the velocity is pushed forward by the forward map's Jacobian Q = B^-1 at y:
  u_out(x) = Q u_in(y).

Scalars and velocity are read at y by cubic B-spline interpolation (``scipy.ndimage``, order 3)
of the cell-centred samples; a preimage outside the frame reads the border samples. Cubic
interpolation can overshoot next to sharp fronts, so scalars are clipped to the input's range
(no negative density appears); the report's mass change includes that clipping.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from scipy import ndimage

from jetsolve.deform.flow import TimeField, flow_map
from jetsolve.formats.divergence import divergence

__all__ = ["DeformReport", "Frame", "deform_frame", "INTERPOLATION"]

INTERPOLATION = "cubic B-spline (order 3), scalars clipped to the input's range"


@dataclass(frozen=True)
class Frame:
    """One simulation frame on a cell-centred grid: a velocity and/or named scalars.

    ``velocity`` has shape (*resolution, d); each scalar has shape resolution. Sample i of
    axis k sits at ``bounds_min[k] + (i + 0.5) * (bounds_max[k] - bounds_min[k]) / N_k``.
    """

    bounds_min: np.ndarray
    bounds_max: np.ndarray
    velocity: np.ndarray | None = None
    scalars: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        lo = np.asarray(self.bounds_min, dtype=float)
        hi = np.asarray(self.bounds_max, dtype=float)
        if self.velocity is None and not self.scalars:
            raise ValueError("the frame holds neither a velocity nor a scalar (e.g. density)")
        if lo.shape != hi.shape or lo.ndim != 1 or lo.size not in (2, 3):
            raise ValueError(f"bounds must be two vectors of 2 or 3 numbers, got {lo} and {hi}")
        if not np.all(hi > lo):
            raise ValueError(f"bounds_max must exceed bounds_min on every axis: {lo} .. {hi}")
        d = lo.size
        shape = None
        if self.velocity is not None:
            v = np.asarray(self.velocity)
            if v.ndim != d + 1 or v.shape[-1] != d:
                raise ValueError(f"velocity must have shape (*resolution, {d}), got {v.shape}")
            shape = v.shape[:-1]
            _check_finite("velocity", v)
        for name, values in self.scalars.items():
            s = np.asarray(values)
            if s.ndim != d:
                raise ValueError(f"scalar {name!r} must have {d} axes, got shape {s.shape}")
            if shape is not None and s.shape != shape:
                raise ValueError(
                    f"scalar {name!r} has shape {s.shape} but the grid is {shape}: "
                    "every array of a frame must share one grid"
                )
            shape = s.shape
            _check_finite(f"scalar {name!r}", s)
        object.__setattr__(self, "bounds_min", lo)
        object.__setattr__(self, "bounds_max", hi)
        object.__setattr__(self, "scalars", MappingProxyType(dict(self.scalars)))

    @property
    def dim(self) -> int:
        return self.bounds_min.size

    @property
    def resolution(self) -> tuple:
        if self.velocity is not None:
            return tuple(np.shape(self.velocity)[:-1])
        return tuple(np.shape(next(iter(self.scalars.values()))))

    @property
    def spacing(self) -> np.ndarray:
        return (self.bounds_max - self.bounds_min) / np.array(self.resolution)

    def points(self) -> np.ndarray:
        """Cell centres in 'ij' order, shape (prod(resolution), d)."""
        axes = [
            self.bounds_min[k] + (np.arange(n) + 0.5) * self.spacing[k]
            for k, n in enumerate(self.resolution)
        ]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


def _check_finite(what: str, values: np.ndarray) -> None:
    if not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0]
        raise ValueError(
            f"{what} holds NaN or infinity (first at index {tuple(int(i) for i in bad)})"
        )


@dataclass(frozen=True)
class DeformReport:
    """What a deformation did, for the CLI report and the editor."""

    time: float
    steps: int
    interpolation: str
    det_min: float
    det_max: float
    max_displacement: float
    mass: dict  # scalar name -> {"before", "after", "relative_change"}
    divergence: dict | None  # {"before": {max, mean}, "after": {max, mean}} by finite differences

    def to_dict(self) -> dict:
        return {
            "time": self.time,
            "steps": self.steps,
            "interpolation": self.interpolation,
            "detQ": {"min": self.det_min, "max": self.det_max},
            "maxDisplacement": self.max_displacement,
            "mass": self.mass,
            "divergence": self.divergence,
        }


def _sample(values: np.ndarray, frame: Frame, points: np.ndarray) -> np.ndarray:
    """Cubic B-spline interpolation of cell-centred samples at world points."""
    index = (points - frame.bounds_min) / frame.spacing - 0.5
    return ndimage.map_coordinates(
        np.asarray(values, dtype=float), index.T, order=3, mode="nearest", prefilter=True
    )


def _fd_divergence(velocity: np.ndarray, spacing) -> dict:
    div = np.abs(divergence(velocity, spacing))
    return {"max": float(div.max()), "mean": float(div.mean())}


def deform_frame(
    field: TimeField,
    frame: Frame,
    time: float,
    steps: int = 16,
    *,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[Frame, DeformReport]:
    """The frame deformed by ``field`` over the edit time ``time``, on the same grid.

    Parameters
    ----------
    field : TimeField
        The designed flow (``SteadyField(jet_field)`` for a still scene).
    frame : Frame
    time : float
        Edit time T (the flow's units); 0 returns the frame unchanged.
    steps : int
        RK4 steps along each backward path.
    """
    if field.dim != frame.dim:
        raise ValueError(f"the scene is {field.dim}D but the frame is {frame.dim}D")
    shape = frame.resolution
    x = frame.points()
    back = flow_map(
        field, x, -float(time), steps, start=float(time), should_stop=should_stop, progress=progress
    )
    y, b = back.points, back.jacobian
    det = np.linalg.det(b)
    cell = float(np.prod(frame.spacing))

    scalars, mass = {}, {}
    for name, values in frame.scalars.items():
        src = np.asarray(values)
        out = np.clip(_sample(src, frame, y), src.min(), src.max()).reshape(shape)
        before, after = float(src.sum() * cell), float(out.sum() * cell)
        change = (after - before) / abs(before) if before else 0.0
        mass[name] = {"before": before, "after": after, "relative_change": change}
        scalars[name] = out.astype(src.dtype, copy=False)

    velocity, div = None, None
    if frame.velocity is not None:
        src = np.asarray(frame.velocity)
        at_y = np.stack([_sample(src[..., k], frame, y) for k in range(frame.dim)], axis=1)
        pushed = np.linalg.solve(b, at_y[:, :, None])[:, :, 0]  # Q u = B^-1 u
        velocity = pushed.reshape(*shape, frame.dim).astype(src.dtype, copy=False)
        div = {
            "before": _fd_divergence(src, frame.spacing),
            "after": _fd_divergence(velocity, frame.spacing),
        }

    report = DeformReport(
        time=float(time),
        steps=int(steps),
        interpolation=INTERPOLATION,
        det_min=float(det.min()),
        det_max=float(det.max()),
        max_displacement=float(np.linalg.norm(x - y, axis=1).max()),
        mass=mass,
        divergence=div,
    )
    out = Frame(frame.bounds_min, frame.bounds_max, velocity, scalars)
    return out, report
