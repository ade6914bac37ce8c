"""A first look at an imported velocity grid, before it is fitted (issue 8, "Import").

What the user needs to decide whether and how to project a field: its grid and
box, its speeds, its finite-difference divergence (what the fit will remove),
one slice of it as small images (speed and divergence) and streamlines traced
on the grid by (tri)linear interpolation (3D: of the in-plane velocity on the
slice).

Slices use 'ij' order like the grids: a slice across ``axis`` keeps the other
axes in ascending order, ``u`` (horizontal) then ``v`` (vertical); image values
are ``values[iu, iv]``.  Images wider than :data:`MAX_IMAGE_SIZE` are
block-averaged (a block keeps its mean), so a 512^2 slice travels as 128^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.formats.grid import ImportedField
from jetsolve.trace.seeding import grid_seeds_3d
from jetsolve.trace.streamlines import TraceParams, trace_streamlines

__all__ = [
    "AXES",
    "MAX_IMAGE_SIZE",
    "LEVELS",
    "PREVIEW_SEEDS",
    "MAX_LINE_VERTICES",
    "LINE_STEPS",
    "cell_grid_field",
    "FieldSummary",
    "summarize",
    "ScalarImage",
    "scalar_image",
    "slice_axes",
    "take_slice",
    "FieldSlice",
    "check_slice",
    "field_slice",
    "interpolated_velocity",
    "in_plane_velocity",
]

AXES = "xyz"
#: Largest side of a slice image, in pixels.
MAX_IMAGE_SIZE = 128
#: Image values travel quantised to 0..LEVELS (enough for a colour map, 8 bits).
LEVELS = 255
#: Streamlines of a preview (seeds on a jittered grid of the slice).
PREVIEW_SEEDS = 40
#: Most vertices of one preview streamline (longer ones are thinned).
MAX_LINE_VERTICES = 160
#: Most integration steps per direction of a preview streamline.
LINE_STEPS = 120


def cell_grid_field(imported: ImportedField) -> GridField:
    """The imported grid as cell-centred samples (what the fit and the preview use).

    Node-sampled files put the first and last samples on the box; the cells
    around those samples tile a box larger by half a cell on every side.
    """
    lo, hi = imported.bounds_min, imported.bounds_max
    if imported.sampling == "node":
        res = np.array(imported.resolution, dtype=float)
        if np.any(res < 2):
            raise ValueError(
                f"every axis needs at least 2 samples, got {list(imported.resolution)}"
            )
        h = (hi - lo) / (res - 1)
        lo, hi = lo - 0.5 * h, hi + 0.5 * h
    return GridField(imported.velocity, lo, hi)


@dataclass(frozen=True)
class FieldSummary:
    """Numbers about a grid: box, speeds and finite-difference divergence.

    ``div_max`` and ``div_mean`` are of |div u| by :meth:`GridField.divergence`
    (the numbers the projection report calls ``inputFdMax`` / ``inputFdMean``);
    ``div_relative`` is ``div_max * min(h) / max|u|`` (0 for a zero field).
    """

    dim: int
    resolution: tuple
    bounds_min: tuple
    bounds_max: tuple
    spacing: tuple
    max_speed: float
    mean_speed: float
    div_max: float
    div_mean: float
    div_relative: float


def summarize(data: GridField) -> FieldSummary:
    """Box, speeds and divergence of ``data``."""
    speed = np.linalg.norm(data.velocity, axis=-1)
    div = np.abs(data.divergence())
    max_speed = float(speed.max())
    div_max = float(div.max())
    h = float(np.min(data.grid.spacing))
    return FieldSummary(
        dim=data.dim,
        resolution=tuple(int(n) for n in data.grid.resolution),
        bounds_min=tuple(map(float, data.grid.bounds_min)),
        bounds_max=tuple(map(float, data.grid.bounds_max)),
        spacing=tuple(map(float, data.grid.spacing)),
        max_speed=max_speed,
        mean_speed=float(speed.mean()),
        div_max=div_max,
        div_mean=float(div.mean()),
        div_relative=div_max * h / max_speed if max_speed > 0 else 0.0,
    )


@dataclass(frozen=True)
class ScalarImage:
    """A small image of one scalar: ``values[iu, iv]`` and the range its colours span.

    ``symmetric`` images (signed quantities such as the divergence) span
    ``[-m, m]`` with ``m = max |value|`` so that zero sits mid-scale.
    """

    values: np.ndarray
    vmin: float
    vmax: float
    symmetric: bool = False

    @property
    def width(self) -> int:
        return int(self.values.shape[0])

    @property
    def height(self) -> int:
        return int(self.values.shape[1])

    def levels(self) -> np.ndarray:
        """Values quantised to 0..LEVELS, row by row (``levels[iv * width + iu]``), uint8."""
        span = self.vmax - self.vmin
        if not span > 0:
            q = np.full(self.values.shape, LEVELS // 2 if self.symmetric else 0, dtype=np.uint8)
        else:
            q = np.clip(np.rint((self.values - self.vmin) / span * LEVELS), 0, LEVELS).astype(
                np.uint8
            )
        return q.T.ravel()


def scalar_image(values, symmetric: bool = False, max_size: int = MAX_IMAGE_SIZE) -> ScalarImage:
    """A :class:`ScalarImage` of a 2D array (block-averaged down to ``max_size`` per side).

    Parameters
    ----------
    values : array_like, shape (nu, nv)
    symmetric : bool
        Span ``[-max|v|, max|v|]`` instead of ``[min v, max v]``.
    max_size : int
        Largest side of the image.
    """
    a = np.asarray(values, dtype=float)
    if a.ndim != 2 or min(a.shape) < 1:
        raise ValueError(f"values must be a non-empty 2D array, got shape {a.shape}")
    if max_size < 1:
        raise ValueError(f"max_size must be >= 1, got {max_size}")
    a = _block_mean(_block_mean(a, 0, max_size), 1, max_size)
    if symmetric:
        m = float(np.max(np.abs(a)))
        return ScalarImage(a, -m, m, True)
    return ScalarImage(a, float(a.min()), float(a.max()), False)


def _block_mean(a: np.ndarray, axis: int, max_size: int) -> np.ndarray:
    n = a.shape[axis]
    if n <= max_size:
        return a
    block = math.ceil(n / max_size)
    starts = np.arange(0, n, block)
    counts = np.diff(np.append(starts, n)).astype(float)
    shape = [1, 1]
    shape[axis] = counts.size
    return np.add.reduceat(a, starts, axis=axis) / counts.reshape(shape)


def slice_axes(dim: int, axis: int) -> tuple[int, int]:
    """The in-plane axes (u, v) of a slice across ``axis`` (2D: the field's own x, y)."""
    if dim == 2:
        return 0, 1
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2 (x, y or z), got {axis}")
    u, v = (k for k in range(3) if k != axis)
    return u, v


def take_slice(scalar: np.ndarray, axis: int, index: int) -> np.ndarray:
    """``scalar`` (shape resolution) at one index across ``axis``; 2D arrays are returned whole."""
    if scalar.ndim == 2:
        return scalar
    return np.take(scalar, index, axis=axis)


@dataclass(frozen=True)
class FieldSlice:
    """One slice of a grid: where it is, its speed and divergence images, and streamlines.

    ``lines`` are polylines in the slice's (u, v) coordinates: in 2D the
    streamlines themselves; in 3D the streamlines of the in-plane velocity on
    the slice (:func:`in_plane_velocity`).  For 2D fields ``axis`` is 2 and
    ``index`` 0.
    """

    axis: int
    index: int
    count: int
    coordinate: float
    u_axis: int
    v_axis: int
    u_range: tuple
    v_range: tuple
    speed: ScalarImage
    divergence: ScalarImage
    lines: tuple


def check_slice(data: GridField, axis: int | None, index: int | None) -> tuple[int, int]:
    """(axis, index) with the defaults filled (z, the middle) and checked.

    Raises ValueError naming the bad one.
    """
    if data.dim == 2:
        if axis not in (None, 2):
            raise ValueError(
                "axis: a 2D field has only the z slice (its own plane), got "
                f"{AXES[axis] if axis in (0, 1) else axis}"
            )
        if index not in (None, 0):
            raise ValueError(f"index: a 2D field has one slice (index 0), got {index}")
        return 2, 0
    axis = 2 if axis is None else axis
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2 (x, y or z), got {axis}")
    n = data.grid.resolution[axis]
    index = n // 2 if index is None else index
    if not 0 <= index < n:
        raise ValueError(
            f"index must be in [0, {n - 1}] for axis {AXES[axis]} ({n} samples), got {index}"
        )
    return axis, index


def field_slice(
    data: GridField,
    axis: int | None = None,
    index: int | None = None,
    *,
    seeds: int = PREVIEW_SEEDS,
    max_size: int = MAX_IMAGE_SIZE,
    should_stop=None,
) -> FieldSlice:
    """Images and streamlines of one slice of ``data`` (default: the middle z slice).

    Parameters
    ----------
    data : GridField
    axis : {0, 1, 2}, optional
        Axis across which to slice (3D); 2D fields have only their plane.
    index : int, optional
        Sample index along ``axis``; default the middle one.
    seeds : int
        Streamlines to trace (at most); 0 traces none.
    max_size : int
        Largest side of the images.
    should_stop : callable, optional
        Polled while tracing; True raises :class:`jetsolve.trace.streamlines.TraceCancelled`.
    """
    axis, index = check_slice(data, axis, index)
    u, v = slice_axes(data.dim, axis)
    g = data.grid
    speed = np.linalg.norm(
        take_slice(data.velocity, axis, index) if data.dim == 3 else data.velocity, axis=-1
    )
    div = take_slice(data.divergence(), axis, index)
    coordinate = float(g.axis(axis)[index]) if data.dim == 3 else 0.0
    lines = _preview_lines(data, axis, coordinate, (u, v), seeds, should_stop) if seeds > 0 else ()
    return FieldSlice(
        axis=axis,
        index=index,
        count=g.resolution[axis] if data.dim == 3 else 1,
        coordinate=coordinate,
        u_axis=u,
        v_axis=v,
        u_range=(float(g.bounds_min[u]), float(g.bounds_max[u])),
        v_range=(float(g.bounds_min[v]), float(g.bounds_max[v])),
        speed=scalar_image(speed, max_size=max_size),
        divergence=scalar_image(div, symmetric=True, max_size=max_size),
        lines=lines,
    )


def interpolated_velocity(data: GridField):
    """``(m, d) -> (m, d)``: the grid (tri)linearly interpolated (for streamlines)."""
    interp = data.interpolator()
    return lambda x: interp(x)


def in_plane_velocity(data: GridField, axis: int, coordinate: float):
    """``(m, 2) -> (m, 2)``: the (u, v) components of the interpolated 3D field on the slice plane.

    3D streamlines leave a slice and, projected onto it, cross each other; the
    in-plane part of the flow draws readable lines that stay on the slice.
    """
    interp = data.interpolator()
    u, v = slice_axes(3, axis)

    def velocity(x):
        p = np.empty((x.shape[0], 3))
        p[:, u], p[:, v], p[:, axis] = x[:, 0], x[:, 1], coordinate
        return interp(p)[:, [u, v]]

    return velocity


def _preview_lines(
    data: GridField, axis: int, coordinate: float, plane: tuple[int, int], count: int, should_stop
):
    g = data.grid
    u, v = plane
    lo2 = np.array([g.bounds_min[u], g.bounds_min[v]])
    hi2 = np.array([g.bounds_max[u], g.bounds_max[v]])
    seeds = grid_seeds_3d(lo2, hi2, count, seed=0, jitter=0.5)
    velocity = (
        interpolated_velocity(data) if data.dim == 2 else in_plane_velocity(data, axis, coordinate)
    )
    # about one box width per direction in at most LINE_STEPS steps: enough to show the flow, cheap
    # on big grids
    length = float(np.max(hi2 - lo2))
    step = max(0.75 * float(np.min(g.spacing)), length / LINE_STEPS)
    params = TraceParams(
        step=step,
        max_steps=max(8, int(math.ceil(length / step))),
        max_length=length,
        min_speed=1e-9 * max(float(np.max(np.abs(data.velocity))), 1e-300),
        bounds_min=tuple(lo2),
        bounds_max=tuple(hi2),
    )
    lines = trace_streamlines(velocity, seeds, params, should_stop=should_stop)
    out = []
    for line in lines:
        pts = line.points
        if pts.shape[0] < 2:
            continue
        if pts.shape[0] > MAX_LINE_VERTICES:
            keep = np.unique(
                np.linspace(0, pts.shape[0] - 1, MAX_LINE_VERTICES).round().astype(int)
            )
            pts = pts[keep]
        out.append(pts)
    return tuple(out)
