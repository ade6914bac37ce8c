"""Cell-centred frame arrays read at any points by cubic B-splines (compiled, all channels at
once): the same interpolation as ``scipy.ndimage.map_coordinates(order=3, mode="nearest")``,
whose border handling it copies (the samples padded by ``PAD`` edge values before the
prefilter, so the mirror boundary's effect has decayed by the first real sample)."""

from __future__ import annotations

import numpy as np

from jetsolve.deform import _cubic

__all__ = ["PAD", "CellSpline"]

#: Edge samples added on every side before the prefilter (as scipy does for mode "nearest").
PAD = 12


class CellSpline:
    """The cubic B-spline of C channels of cell-centred samples (*resolution, C)."""

    def __init__(self, channels: np.ndarray, bounds_min, spacing):
        values = np.asarray(channels, dtype=float)
        d = values.ndim - 1
        padded = np.pad(values, [(PAD, PAD)] * d + [(0, 0)], mode="edge")
        self.coefficients = _cubic.bspline_coefficients(padded)
        h = np.asarray(spacing, dtype=float)
        origin = np.asarray(bounds_min, dtype=float) + (0.5 - PAD) * h
        self.geo = np.concatenate([origin, 1.0 / h])

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The channels at points (m, d), shape (m, C); outside the frame they read the border."""
        return _cubic.sample(self.coefficients, self.geo, points)
