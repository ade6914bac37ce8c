"""The error volume of a 3D projection, compact enough to send once and slice in the browser.

|u_fit - u| at every sample becomes 8-bit levels (level 255 is the volume's largest error, so
every slice shares one colour scale). A side longer than ``MAX_SIDE`` samples is cut into blocks
of ``ceil(n / MAX_SIDE)`` samples that keep their largest error: a thin streak of error stays
visible after the downsampling, where a mean would wash it out.
"""

from __future__ import annotations

import base64
import math

import numpy as np

__all__ = ["LEVELS", "MAX_SIDE", "block_max", "compact_error_volume"]

#: Most voxels along one side of the volume sent to the browser.
MAX_SIDE = 96
#: The level of the largest error.
LEVELS = 255


def block_max(values: np.ndarray, blocks) -> np.ndarray:
    """The largest value of each block of ``blocks[k]`` samples along axis k (the last one of an
    axis may be shorter)."""
    out = np.asarray(values)
    for axis, block in enumerate(blocks):
        if block > 1:
            out = np.maximum.reduceat(out, np.arange(0, out.shape[axis], block), axis=axis)
    return out


def compact_error_volume(err: np.ndarray, bounds_min, bounds_max, max_side: int = MAX_SIDE):
    """The payload of ``err`` (shape (nx, ny, nz)): levels as base64 bytes, C order
    (``levels[(i * ny + j) * nz + k]`` of the sent ``resolution``), value = level / 255 * max.

    ``block`` says how many field samples along each axis one voxel holds (1: every sample).
    """
    err = np.asarray(err, dtype=np.float32)
    if err.ndim != 3 or min(err.shape) < 1:
        raise ValueError(f"the error volume must be a non-empty 3D array, got shape {err.shape}")
    if max_side < 1:
        raise ValueError(f"max_side must be >= 1, got {max_side}")
    blocks = [math.ceil(n / max_side) for n in err.shape]
    small = block_max(err, blocks)
    peak = float(small.max())
    if peak > 0 and math.isfinite(peak):
        levels = np.clip(np.rint(small / peak * LEVELS), 0, LEVELS).astype(np.uint8)
    else:
        levels = np.zeros(small.shape, dtype=np.uint8)
    return {
        "resolution": [int(n) for n in small.shape],
        "fieldResolution": [int(n) for n in err.shape],
        "block": blocks,
        "boundsMin": [float(v) for v in bounds_min],
        "boundsMax": [float(v) for v in bounds_max],
        "max": peak,
        "encoding": "uint8-base64",
        "levels": base64.b64encode(np.ascontiguousarray(levels).tobytes()).decode("ascii"),
    }
