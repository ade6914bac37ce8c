"""A velocity field sampled on a cell-centred grid, and finite differences on it.

This is what imports (simulation caches) give and what exports write; the
projection fits particles to it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from jetsolve.field.sampling import GridSpec

__all__ = ["GridField"]


@dataclass(frozen=True)
class GridField:
    """Velocity samples ``velocity[ix, iy, (iz,) c]`` at the cell centres of ``grid``."""

    grid: GridSpec
    velocity: np.ndarray

    def __init__(self, velocity, bounds_min, bounds_max):
        v = np.asarray(velocity, dtype=float)
        if v.ndim not in (3, 4) or v.shape[-1] != v.ndim - 1:
            raise ValueError(
                f"velocity must have shape (NX, NY, 2) or (NX, NY, NZ, 3), got {v.shape}"
            )
        if v.size == 0:
            raise ValueError("velocity grid is empty")
        if not np.all(np.isfinite(v)):
            bad = np.argwhere(~np.isfinite(v))[0]
            raise ValueError(f"velocity contains NaN or Inf (first at index {bad.tolist()})")
        if any(n < 2 for n in v.shape[:-1]):
            raise ValueError(f"every axis needs at least 2 samples, got {list(v.shape[:-1])}")
        object.__setattr__(self, "grid", GridSpec(v.shape[:-1], bounds_min, bounds_max))
        object.__setattr__(self, "velocity", v)

    @property
    def dim(self) -> int:
        return self.grid.dim

    def points(self) -> np.ndarray:
        """Sample positions (M, d) in 'ij' order, matching ``values()``."""
        return self.grid.points()

    def values(self) -> np.ndarray:
        """Velocities (M, d) in 'ij' order."""
        return self.velocity.reshape(-1, self.dim)

    def gradient(self) -> np.ndarray:
        """Central-difference gradient, shape (*resolution, d, d): ``[..., i, l] = du_i/dx_l``."""
        h = self.grid.spacing
        return np.stack(
            [
                np.stack(np.gradient(self.velocity[..., i], *h, edge_order=2), axis=-1)
                for i in range(self.dim)
            ],
            axis=-2,
        )

    def divergence(self) -> np.ndarray:
        """Finite-difference divergence, shape resolution."""
        h = self.grid.spacing
        return sum(
            np.gradient(self.velocity[..., i], h[i], axis=i, edge_order=2) for i in range(self.dim)
        )

    def vorticity_magnitude(self) -> np.ndarray:
        """|curl u| (3D) or |du_y/dx - du_x/dy| (2D) by finite differences, shape resolution."""
        g = self.gradient()
        if self.dim == 2:
            return np.abs(g[..., 1, 0] - g[..., 0, 1])
        w = np.stack(
            [g[..., 2, 1] - g[..., 1, 2], g[..., 0, 2] - g[..., 2, 0], g[..., 1, 0] - g[..., 0, 1]],
            -1,
        )
        return np.linalg.norm(w, axis=-1)

    def interpolator(self) -> RegularGridInterpolator:
        """(Tri)linear interpolation of the samples, clamped to the outermost cell centres."""
        axes = [self.grid.axis(k) for k in range(self.dim)]
        return RegularGridInterpolator(
            axes, self.velocity, method="linear", bounds_error=False, fill_value=None
        )

    def resampled(self, resolution) -> GridField:
        """The field linearly interpolated onto a grid of another resolution, same bounds."""
        target = GridSpec(resolution, self.grid.bounds_min, self.grid.bounds_max)
        pts = _clamp(target.points(), self.grid)
        v = self.interpolator()(pts).reshape(*target.resolution, self.dim)
        return GridField(v, self.grid.bounds_min, self.grid.bounds_max)


def _clamp(points, grid: GridSpec) -> np.ndarray:
    lo = grid.bounds_min + 0.5 * grid.spacing
    hi = grid.bounds_max - 0.5 * grid.spacing
    return np.clip(points, lo, hi)
