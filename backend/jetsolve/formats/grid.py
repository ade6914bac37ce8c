"""The two records every format shares: a grid to write and a field read back.

Arrays use 'ij' indexing, ``velocity[ix, iy, (iz,) c]``, on cell-centred samples:
sample i along axis k sits at ``bounds_min[k] + (i + 0.5) h_k`` with
``h_k = (bounds_max[k] - bounds_min[k]) / N_k``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

__all__ = ["SAMPLINGS", "ExportGrid", "ImportedField", "slice_2d_as_3d"]

#: Sampling names: values at cell centres (ours) or at the corners of the box's lattice.
SAMPLINGS = ("cell", "node")


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr


def _check_velocity(velocity, name: str = "velocity") -> np.ndarray:
    v = np.asarray(velocity)
    if v.ndim not in (3, 4) or v.shape[-1] != v.ndim - 1:
        raise ValueError(f"{name} must have shape (NX, NY, 2) or (NX, NY, NZ, 3), got {v.shape}")
    if min(v.shape[:-1]) < 1:
        raise ValueError(f"{name} must have at least one sample per axis, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} contains NaN or Inf")
    return v


def _check_bounds(lo, hi, d: int) -> tuple[np.ndarray, np.ndarray]:
    lo = np.asarray(lo, dtype=float).copy()
    hi = np.asarray(hi, dtype=float).copy()
    if lo.shape != (d,) or hi.shape != (d,):
        raise ValueError(
            f"bounds_min and bounds_max must have shape ({d},), got {lo.shape} and {hi.shape}"
        )
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise ValueError(
            f"bounds must be finite with max > min on every axis, got min {lo.tolist()} max "
            f"{hi.tolist()}"
        )
    return lo, hi


@dataclass(frozen=True)
class ExportGrid:
    """A sampled velocity grid in the target host's axes, ready for a writer.

    Parameters
    ----------
    velocity : ndarray, shape (NX, NY, 2) or (NX, NY, NZ, 3)
        Cell-centred samples, float32 (converted).
    bounds_min, bounds_max : ndarray, shape (d,)
        The box the cells tile, in the host's units.
    up_axis, handedness, units : str
        Host frame description stored by the formats that have room for it.
    grid_name : str
        Name of the grid (OpenVDB) or array (VTI).
    extras : mapping of str to ndarray
        Optional point arrays (VTI): shape (*resolution,) or (*resolution, c).
    """

    velocity: np.ndarray
    bounds_min: np.ndarray
    bounds_max: np.ndarray
    up_axis: str = "y"
    handedness: str = "right"
    units: str = "scene"
    grid_name: str = "velocity"
    extras: Mapping = field(default_factory=dict)

    def __post_init__(self):
        v = _check_velocity(self.velocity).astype(np.float32)
        lo, hi = _check_bounds(self.bounds_min, self.bounds_max, v.ndim - 1)
        extras = {}
        for name, arr in dict(self.extras).items():
            a = np.asarray(arr, dtype=np.float32)
            if a.shape[: v.ndim - 1] != v.shape[:-1] or a.ndim > v.ndim:
                raise ValueError(
                    f"extras[{name!r}] must have shape {v.shape[:-1]} (+ components), got {a.shape}"
                )
            extras[name] = _frozen(a)
        object.__setattr__(self, "velocity", _frozen(v))
        object.__setattr__(self, "bounds_min", _frozen(lo))
        object.__setattr__(self, "bounds_max", _frozen(hi))
        object.__setattr__(self, "extras", MappingProxyType(extras))

    @property
    def dim(self) -> int:
        return self.velocity.ndim - 1

    @property
    def resolution(self) -> tuple:
        return tuple(self.velocity.shape[:-1])

    @property
    def spacing(self) -> np.ndarray:
        """Cell size per axis, shape (d,)."""
        return (self.bounds_max - self.bounds_min) / np.array(self.resolution)

    @property
    def voxels(self) -> int:
        return int(np.prod(self.resolution))


@dataclass(frozen=True)
class ImportedField:
    """A velocity grid read from a file, in the file's own axes.

    Attributes
    ----------
    velocity : ndarray, shape (NX, NY, 2) or (NX, NY, NZ, 3), float
    bounds_min, bounds_max : ndarray, shape (d,)
        The box: for cell sampling the cells tile it, for node sampling the
        first and last samples sit on it.
    sampling : {"cell", "node"}
    metadata : mapping
        What the file said about itself (format, grid name, up axis, units...).
    """

    velocity: np.ndarray
    bounds_min: np.ndarray
    bounds_max: np.ndarray
    sampling: str = "cell"
    metadata: Mapping = field(default_factory=dict)

    def __post_init__(self):
        v = _check_velocity(self.velocity)
        if not np.issubdtype(v.dtype, np.floating):
            raise ValueError(f"velocity must hold floats, got dtype {v.dtype}")
        lo, hi = _check_bounds(self.bounds_min, self.bounds_max, v.ndim - 1)
        if self.sampling not in SAMPLINGS:
            raise ValueError(f"sampling must be one of {SAMPLINGS}, got {self.sampling!r}")
        object.__setattr__(self, "velocity", _frozen(np.array(v)))
        object.__setattr__(self, "bounds_min", _frozen(lo))
        object.__setattr__(self, "bounds_max", _frozen(hi))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))

    @property
    def dim(self) -> int:
        return self.velocity.ndim - 1

    @property
    def resolution(self) -> tuple:
        return tuple(self.velocity.shape[:-1])

    def points(self) -> np.ndarray:
        """Sample positions, flattened in 'ij' order: shape (prod(resolution), d)."""
        axes = [self.axis(k) for k in range(self.dim)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def axis(self, k: int) -> np.ndarray:
        """Sample coordinates along axis k, shape (N_k,)."""
        n = self.resolution[k]
        lo, hi = self.bounds_min[k], self.bounds_max[k]
        if self.sampling == "cell":
            return lo + (np.arange(n) + 0.5) * (hi - lo) / n
        return np.linspace(lo, hi, n) if n > 1 else np.array([0.5 * (lo + hi)])


def slice_2d_as_3d(
    velocity: np.ndarray, bounds_min, bounds_max
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Embed a 2D grid as one Z slice: z component 0, the slice centred on z = 0.

    Parameters
    ----------
    velocity : ndarray, shape (NX, NY, 2)
    bounds_min, bounds_max : array_like, shape (2,)

    Returns
    -------
    velocity : ndarray, shape (NX, NY, 1, 3)
    bounds_min, bounds_max : ndarray, shape (3,)
        z spans [-h/2, h/2] with h the smaller in-plane cell size, so the one
        sample sits at z = 0 and cells stay about cubic.
    """
    lo = np.asarray(bounds_min, dtype=float)
    hi = np.asarray(bounds_max, dtype=float)
    h = float(np.min((hi - lo) / np.array(velocity.shape[:2])))
    out = np.zeros((*velocity.shape[:2], 1, 3), dtype=velocity.dtype)
    out[:, :, 0, :2] = velocity
    return out, np.append(lo, -0.5 * h), np.append(hi, 0.5 * h)
