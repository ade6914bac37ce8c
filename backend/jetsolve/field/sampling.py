"""Sampling a field on cell-centred grids, in slabs so memory stays bounded.

Sample i along an axis sits at ``min + (i + 0.5) (max - min) / N``; arrays use
'ij' indexing: ``velocity[ix, iy, (iz,) c]``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jetsolve.errors import Cancelled
from jetsolve.field.jet_field import JetField

__all__ = ["POINTS_PER_SLAB", "GridSpec", "sample_velocity", "probe_divergence"]

#: Grid points evaluated per call of the field: bounds the temporaries, and is
#: large enough (4 planes of 256^2) for the tensor-grid fast path to pay.
POINTS_PER_SLAB = 1 << 18


@dataclass(frozen=True)
class GridSpec:
    """A cell-centred grid: resolution per axis and the box it covers."""

    resolution: tuple
    bounds_min: np.ndarray
    bounds_max: np.ndarray

    def __init__(self, resolution, bounds_min, bounds_max):
        res = tuple(int(r) for r in resolution)
        lo = np.asarray(bounds_min, dtype=float)
        hi = np.asarray(bounds_max, dtype=float)
        if len(res) not in (2, 3) or lo.shape != (len(res),) or hi.shape != (len(res),):
            raise ValueError(
                f"resolution and bounds must all have 2 or 3 entries, got {len(res)}, {lo.shape}, "
                f"{hi.shape}"
            )
        if any(r < 1 for r in res):
            raise ValueError(f"resolution must be >= 1 on every axis, got {list(res)}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise ValueError(
                f"bounds must be finite with max > min on every axis, got min {lo.tolist()} max "
                f"{hi.tolist()}"
            )
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "bounds_min", lo)
        object.__setattr__(self, "bounds_max", hi)

    @property
    def dim(self) -> int:
        return len(self.resolution)

    @property
    def spacing(self) -> np.ndarray:
        return (self.bounds_max - self.bounds_min) / np.array(self.resolution)

    def axis(self, k: int) -> np.ndarray:
        """Sample coordinates along axis k, shape (N_k,)."""
        return self.bounds_min[k] + (np.arange(self.resolution[k]) + 0.5) * self.spacing[k]

    def points(self, x_slice=slice(None)) -> np.ndarray:
        """Points of the grid (or of a range of x indices), flattened in 'ij' order: (m, d)."""
        axes = [self.axis(0)[x_slice]] + [self.axis(k) for k in range(1, self.dim)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


def sample_velocity(
    field: JetField,
    grid: GridSpec,
    *,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    dtype=np.float32,
) -> np.ndarray:
    """Velocity on the grid, shape (*resolution, d), evaluated in x-slabs.

    ``progress`` receives the fraction done after every slab; ``should_stop``
    is checked between slabs and raises :class:`Cancelled` when it returns True.
    """
    if grid.dim != field.dim:
        raise ValueError(f"grid has dim {grid.dim}, field has dim {field.dim}")
    nx = grid.resolution[0]
    per_x = int(np.prod(grid.resolution[1:]))
    step = max(1, POINTS_PER_SLAB // per_x)
    out = np.empty((*grid.resolution, grid.dim), dtype=dtype)
    for start in range(0, nx, step):
        if should_stop is not None and should_stop():
            raise Cancelled("sampling was cancelled")
        stop = min(nx, start + step)
        axes = [grid.axis(0)[start:stop]] + [grid.axis(k) for k in range(1, grid.dim)]
        out[start:stop] = field.velocity_on_grid(axes)
        if progress is not None:
            progress(stop / nx)
    return out


def probe_divergence(field: JetField, grid: GridSpec) -> float:
    """max |div u| (analytic, from the gradient) over the grid's points."""
    return float(np.abs(field.divergence(grid.points())).max(initial=0.0))
