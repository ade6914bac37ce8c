"""Host axis presets: from our frame (Y-up, right-handed) to a target application's.

Every preset is a signed axis permutation plus a length scale: host axis k is
``sign[k]`` times our axis ``source[k]``, and host lengths are ``scale`` times
ours.  On a cell-centred grid a negative sign reverses the voxel order along
that axis *and* negates that velocity component (a mirror or a rotation,
never one without the other).  Velocities are not scaled: a field in m/s stays
in the same numbers when the host measures space in centimetres.

=========  ===========  ==========  =====  ======  ===========================
preset     host (x,y,z) handedness  up     scale   grid name
=========  ===========  ==========  =====  ======  ===========================
identity   ( x,  y,  z) right       y      1       velocity
unreal     ( x,  z,  y) left        z      100     velocity (bounds in cm)
unity      (-x,  y,  z) left        y      1       velocity
houdini    ( x,  y,  z) right       y      1       vel
blender    ( x, -z,  y) right       z      1       velocity (Y-up to Z-up)
=========  ===========  ==========  =====  ======  ===========================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "AxisPreset",
    "PRESETS",
    "get_preset",
    "HostGrid",
    "map_grid",
    "unmap_grid",
    "map_points",
    "map_vectors",
]


@dataclass(frozen=True)
class AxisPreset:
    """A signed axis permutation with a length scale and the host's frame names."""

    name: str
    source: tuple
    sign: tuple
    scale: float
    up_axis: str
    handedness: str
    units: str
    grid_name: str
    description: str

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 signed permutation R with host = R @ ours (components)."""
        r = np.zeros((3, 3))
        for k in range(3):
            r[k, self.source[k]] = self.sign[k]
        return r

    @property
    def is_identity(self) -> bool:
        return self.source == (0, 1, 2) and self.sign == (1, 1, 1) and self.scale == 1.0


#: Presets by name; tests import this table.
PRESETS = {
    p.name: p
    for p in (
        AxisPreset(
            "identity",
            (0, 1, 2),
            (1, 1, 1),
            1.0,
            "y",
            "right",
            "scene",
            "velocity",
            "our axes unchanged (Y-up, right-handed)",
        ),
        AxisPreset(
            "unreal",
            (0, 2, 1),
            (1, 1, 1),
            100.0,
            "z",
            "left",
            "cm",
            "velocity",
            "Unreal: (x, z, y), Z-up left-handed, bounds x100 (cm)",
        ),
        AxisPreset(
            "unity",
            (0, 1, 2),
            (-1, 1, 1),
            1.0,
            "y",
            "left",
            "scene",
            "velocity",
            "Unity: X voxel order reversed and x negated, Y-up left-handed",
        ),
        AxisPreset(
            "houdini",
            (0, 1, 2),
            (1, 1, 1),
            1.0,
            "y",
            "right",
            "scene",
            "vel",
            "Houdini: identity (Y-up), grid named 'vel'",
        ),
        AxisPreset(
            "blender",
            (0, 2, 1),
            (1, -1, 1),
            1.0,
            "z",
            "right",
            "scene",
            "velocity",
            "Blender: Y-up to Z-up rotation (x, -z, y), grid 'velocity'",
        ),
    )
}


def get_preset(name: str) -> AxisPreset:
    """The preset called ``name``; ValueError listing the known ones otherwise."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {name!r}") from None


class HostGrid(NamedTuple):
    """A grid in other axes: velocity (NX, NY, NZ, 3), bounds_min and bounds_max (3,)."""

    velocity: np.ndarray
    bounds_min: np.ndarray
    bounds_max: np.ndarray


def map_grid(preset: AxisPreset, velocity: np.ndarray, bounds_min, bounds_max) -> HostGrid:
    """Map a 3D cell-centred grid to the preset's host axes.

    Parameters
    ----------
    velocity : ndarray, shape (NX, NY, NZ, 3)
    bounds_min, bounds_max : array_like, shape (3,)

    Returns
    -------
    HostGrid
        ``velocity`` of shape (N_source[0], N_source[1], N_source[2], 3) with
        ``velocity'[..., k] = sign[k] velocity[..., source[k]]`` and reversed
        along the axes with sign -1; bounds permuted, mirrored and scaled.
    """
    if velocity.ndim != 4 or velocity.shape[-1] != 3:
        raise ValueError(
            f"velocity must have shape (NX, NY, NZ, 3) to map axes, got {velocity.shape}"
        )
    lo = np.asarray(bounds_min, dtype=float)
    hi = np.asarray(bounds_max, dtype=float)
    v = np.transpose(velocity, (*preset.source, 3))
    flips = tuple(k for k in range(3) if preset.sign[k] < 0)
    if flips:
        v = np.flip(v, axis=flips)
    v = v[..., list(preset.source)] * np.array(preset.sign, dtype=velocity.dtype)
    new_lo = np.empty(3)
    new_hi = np.empty(3)
    for k in range(3):
        s = preset.source[k]
        new_lo[k], new_hi[k] = (lo[s], hi[s]) if preset.sign[k] > 0 else (-hi[s], -lo[s])
    return HostGrid(np.ascontiguousarray(v), preset.scale * new_lo, preset.scale * new_hi)


def unmap_grid(preset: AxisPreset, velocity: np.ndarray, bounds_min, bounds_max) -> HostGrid:
    """Inverse of :func:`map_grid`: host axes back to ours (same shapes)."""
    inverse = np.argsort(preset.source)
    sign_ours = np.array(preset.sign)[inverse]
    back = AxisPreset(
        "inverse",
        tuple(int(i) for i in inverse),
        tuple(int(s) for s in sign_ours),
        1.0 / preset.scale,
        "",
        "",
        "",
        "",
        "",
    )
    return map_grid(back, velocity, bounds_min, bounds_max)


def map_points(preset: AxisPreset, points) -> np.ndarray:
    """Positions in our frame (m, 3) to host positions (m, 3) (scaled)."""
    return preset.scale * (np.asarray(points, dtype=float) @ preset.matrix.T)


def map_vectors(preset: AxisPreset, vectors) -> np.ndarray:
    """Velocity-like vectors (m, 3) to host components (not scaled)."""
    return np.asarray(vectors, dtype=float) @ preset.matrix.T
