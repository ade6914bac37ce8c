"""Deform a simulation frame by a flow: scalars carried along, velocity pushed forward.

For each output sample x the flow runs backward over the edit time T to the preimage y, with
the Jacobian B = dy/dx of that backward map. Then (thesis 7.1-7.2, algorithms 7-10):

- every scalar (density, temperature, a level set) is carried: s_out(x) = s_in(y);
- the velocity is pushed forward by the forward map's Jacobian Q = B^-1 at y:
  u_out(x) = Q u_in(y).

Two methods give y and B: ``"exact"`` integrates every sample's path through the field (the
reference, :func:`~jetsolve.deform.flow.flow_map`); ``"grid"`` (the default) samples the field
on a grid, integrates a coarse lattice's paths and interpolates the map, checked against exact
paths at a few samples (:mod:`.grid_flow`; its check is in the report's ``map``). A field with
no length scale (no ``length_scale``) always runs exact.

Scalars and velocity are read at y by cubic B-spline interpolation (order 3, the border
samples repeated outside) of the cell-centred samples: ``scipy.ndimage.map_coordinates`` for
"exact", its compiled equal (:mod:`.resample`) for "grid". Cubic interpolation can overshoot
next to sharp fronts, so scalars are clipped to the input's range (no negative density
appears); the report's mass change includes that clipping.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from jetsolve.deform.flow import TimeField, flow_map
from jetsolve.deform.grid_flow import backward_map
from jetsolve.deform.resample import CellSpline
from jetsolve.formats.divergence import divergence
from jetsolve.formats.frame import Frame

__all__ = ["DeformReport", "INTERPOLATION", "METHODS", "deform_frame"]

INTERPOLATION = "cubic B-spline (order 3), scalars clipped to the input's range"
#: How the backward map is computed (see the module docstring).
METHODS = ("grid", "exact")


@dataclass(frozen=True)
class DeformReport:
    """What a deformation did, for the CLI report and the editor."""

    time: float
    steps: int
    interpolation: str
    det_min: float
    det_max: float
    max_displacement: float
    mass: dict  # scalar name -> {"before", "after", "relativeChange"}
    divergence: dict | None  # {"before": {max, mean}, "after": {max, mean}} by finite differences
    method: str = "exact"
    map: dict | None = None  # grid method: its MapCheck as a dict

    def to_dict(self) -> dict:
        return {
            "time": self.time,
            "steps": self.steps,
            "method": self.method,
            "map": self.map,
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


def _frame_axes(frame: Frame) -> list[np.ndarray]:
    return [
        frame.bounds_min[k] + (np.arange(n) + 0.5) * frame.spacing[k]
        for k, n in enumerate(frame.resolution)
    ]


def deform_frame(
    field: TimeField,
    frame: Frame,
    time: float,
    steps: int = 16,
    *,
    method: str = "grid",
    tolerance: float | None = None,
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
    method : {"grid", "exact"}
        How the backward map is computed (module docstring).
    tolerance : float, optional
        "grid": the largest preimage error accepted at the check samples (world units).
    """
    if field.dim != frame.dim:
        raise ValueError(f"the scene is {field.dim}D but the frame is {frame.dim}D")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if getattr(field, "length_scale", None) is None:
        method = "exact"
    shape = frame.resolution
    x = frame.points()
    names = list(frame.scalars)
    sources = [np.asarray(frame.scalars[n]) for n in names]
    if frame.velocity is not None:
        sources += [np.asarray(frame.velocity)[..., k] for k in range(frame.dim)]
    check = None
    if method == "exact":
        back = flow_map(
            field,
            x,
            -float(time),
            steps,
            start=float(time),
            should_stop=should_stop,
            progress=progress,
        )
        y, b = back.points, back.jacobian
        sampled = [_sample(src, frame, y) for src in sources]
    else:
        y, b, map_check = backward_map(
            field,
            _frame_axes(frame),
            float(time),
            steps,
            tolerance=tolerance,
            should_stop=should_stop,
            progress=progress,
        )
        check = map_check.to_dict()
        spline = CellSpline(np.stack(sources, axis=-1), frame.bounds_min, frame.spacing)
        values = spline(y)
        sampled = [values[:, k] for k in range(len(sources))]
    det = np.linalg.det(b)
    cell = float(np.prod(frame.spacing))

    scalars, mass = {}, {}
    for name, src, at_y in zip(names, sources, sampled):
        out = np.clip(at_y, src.min(), src.max()).reshape(shape)
        before, after = float(src.sum() * cell), float(out.sum() * cell)
        change = (after - before) / abs(before) if before else 0.0
        mass[name] = {"before": before, "after": after, "relativeChange": change}
        scalars[name] = out.astype(src.dtype, copy=False)

    velocity, div = None, None
    if frame.velocity is not None:
        src = np.asarray(frame.velocity)
        at_y = np.stack(sampled[len(names) :], axis=1)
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
        method=method,
        map=check,
    )
    out = Frame(frame.bounds_min, frame.bounds_max, velocity, scalars)
    return out, report
