"""A quick look at a deformed frame: one scalar on a plane of pixels, for the editor's backdrop.

The pixels' preimages come from the grid method (:func:`~jetsolve.deform.grid_flow.backward_map`,
no Jacobian, and no check against exact paths unless asked: a preview is redone at every edit,
and the method's accuracy is what its tests bound); the scalar is read there by its cubic
B-spline (given, so that a caller keeps it between edits) and clipped to its range, as
:func:`~jetsolve.deform.frame.deform_frame` does. A 2D frame is one image over its box; a 3D
frame is seen on one slice across an axis, at a cell centre of the frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jetsolve.deform.flow import TimeField, flow_map
from jetsolve.deform.grid_flow import MapCheck, backward_map
from jetsolve.deform.resample import CellSpline
from jetsolve.formats.frame import Frame

__all__ = ["DeformedSlice", "deformed_slice", "scalar_spline"]


@dataclass(frozen=True)
class DeformedSlice:
    """``values[iu, iv]`` (float32) at pixel centres of the plane (u_axis, v_axis)."""

    values: np.ndarray
    axis: int  # across the slice (2D frames: 2, their own plane)
    index: int  # cell index along it (0 in 2D)
    coordinate: float  # world coordinate along it (0 in 2D)
    u_axis: int
    v_axis: int
    u_range: tuple
    v_range: tuple
    max_displacement: float
    check: MapCheck | None  # None when time is 0
    scalar_range: tuple  # (min, max) of the frame's scalar, the values' clip


def scalar_spline(frame: Frame, scalar: str) -> CellSpline:
    """The cubic B-spline a preview reads ``scalar`` from (keep it while the frame stays)."""
    if scalar not in frame.scalars:
        raise ValueError(f"the frame has no scalar {scalar!r} (it has {sorted(frame.scalars)})")
    src = np.asarray(frame.scalars[scalar])
    return CellSpline(src[..., None], frame.bounds_min, frame.spacing)


def _pixels(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def deformed_slice(
    field: TimeField,
    frame: Frame,
    scalar: str,
    time: float,
    steps: int,
    resolution: tuple,
    axis: int | None = None,
    index: int | None = None,
    *,
    spline: CellSpline | None = None,
    check_samples: int = 0,
) -> DeformedSlice:
    """The scalar ``scalar`` of ``frame`` deformed over ``time``, on ``resolution`` pixels.

    3D frames: the slice across ``axis`` (default 2, z) at cell ``index`` (default the middle).
    ``spline`` is :func:`scalar_spline` of the frame and scalar (made here when None);
    ``check_samples`` > 0 checks the map against that many exact paths.
    """
    if scalar not in frame.scalars:
        raise ValueError(f"the frame has no scalar {scalar!r} (it has {sorted(frame.scalars)})")
    if field.dim != frame.dim:
        raise ValueError(f"the scene is {field.dim}D but the frame is {frame.dim}D")
    d = frame.dim
    if d == 2:
        if axis not in (None, 2) or index not in (None, 0):
            raise ValueError("a 2D frame is one image: it takes no slice axis or index")
        axis, index, u, v = 2, 0, 0, 1
    else:
        axis = 2 if axis is None else int(axis)
        if axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {axis}")
        count = frame.resolution[axis]
        index = count // 2 if index is None else int(index)
        if not 0 <= index < count:
            raise ValueError(f"index must be in 0..{count - 1} along that axis, got {index}")
        u, v = [k for k in range(3) if k != axis]
    lo, hi = frame.bounds_min, frame.bounds_max
    width, height = (int(n) for n in resolution)
    axes = [None] * d
    axes[u] = _pixels(lo[u], hi[u], width)
    axes[v] = _pixels(lo[v], hi[v], height)
    coordinate = 0.0
    if d == 3:
        coordinate = float(lo[axis] + (index + 0.5) * frame.spacing[axis])
        axes[axis] = np.array([coordinate])
    mesh = np.meshgrid(*axes, indexing="ij")
    x = np.stack([m.ravel() for m in mesh], axis=1)
    check = None
    if time == 0:
        y = x
    elif getattr(field, "length_scale", None) is None:
        y = flow_map(field, x, -float(time), steps, start=float(time)).points
    else:
        y, _, check = backward_map(
            field,
            axes,
            float(time),
            steps,
            with_jacobian=False,
            check_samples=check_samples,
        )
    src = np.asarray(frame.scalars[scalar])
    spline = spline if spline is not None else scalar_spline(frame, scalar)
    lo_value, hi_value = float(src.min()), float(src.max())
    values = np.clip(spline(y)[:, 0], lo_value, hi_value).reshape(width, height)
    return DeformedSlice(
        values=values.astype(np.float32),
        axis=axis,
        index=index,
        coordinate=coordinate,
        u_axis=u,
        v_axis=v,
        u_range=(float(lo[u]), float(hi[u])),
        v_range=(float(lo[v]), float(hi[v])),
        max_displacement=float(np.linalg.norm(x - y, axis=1).max()) if len(x) else 0.0,
        check=check,
        scalar_range=(lo_value, hi_value),
    )
