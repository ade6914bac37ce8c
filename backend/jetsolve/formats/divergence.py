"""Finite-difference divergence and vorticity of a cell-centred grid.

Derivatives use :func:`numpy.gradient` (second-order central differences
inside, one-sided at the faces); an axis with one sample contributes nothing.
The divergence of a sampled divergence-free field is not zero: it measures
what the discretisation does, which is what the export report shows.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["DivergenceStats", "velocity_gradient", "divergence", "vorticity", "divergence_stats"]


class DivergenceStats(NamedTuple):
    """max and mean of |div u| on a grid, and max |div u| relative to max|u| / min(h)."""

    max_abs: float
    mean_abs: float
    relative: float


def _derivative(component: np.ndarray, axis: int, h: float) -> np.ndarray:
    if component.shape[axis] < 2:
        return np.zeros_like(component)
    return np.gradient(component, h, axis=axis)


def velocity_gradient(velocity: np.ndarray, spacing) -> np.ndarray:
    """du_i/dx_l by finite differences.

    Parameters
    ----------
    velocity : ndarray, shape (*resolution, d)
    spacing : array_like, shape (d,)

    Returns
    -------
    ndarray, shape (*resolution, d, d)
        ``out[..., i, l] = du_i / dx_l``.
    """
    v = np.asarray(velocity, dtype=np.float64)
    h = np.asarray(spacing, dtype=float)
    d = v.shape[-1]
    if v.ndim != d + 1 or h.shape != (d,):
        raise ValueError(
            f"velocity must have shape (*resolution, d) with d = len(spacing), got {v.shape} and "
            f"{h.shape}"
        )
    out = np.empty((*v.shape, d))
    for i in range(d):
        for l in range(d):
            out[..., i, l] = _derivative(v[..., i], l, float(h[l]))
    return out


def divergence(velocity: np.ndarray, spacing) -> np.ndarray:
    """div u by finite differences, shape (*resolution,)."""
    v = np.asarray(velocity, dtype=np.float64)
    h = np.asarray(spacing, dtype=float)
    d = v.shape[-1]
    if v.ndim != d + 1 or h.shape != (d,):
        raise ValueError(
            f"velocity must have shape (*resolution, d) with d = len(spacing), got {v.shape} and "
            f"{h.shape}"
        )
    return sum(_derivative(v[..., k], k, float(h[k])) for k in range(d))


def vorticity(velocity: np.ndarray, spacing) -> np.ndarray:
    """Vorticity by finite differences: (*resolution,) in 2D, (*resolution, 3) in 3D."""
    g = velocity_gradient(velocity, spacing)
    if g.shape[-1] == 2:
        return g[..., 1, 0] - g[..., 0, 1]
    return np.stack(
        [g[..., 2, 1] - g[..., 1, 2], g[..., 0, 2] - g[..., 2, 0], g[..., 1, 0] - g[..., 0, 1]],
        axis=-1,
    )


def divergence_stats(velocity: np.ndarray, spacing) -> DivergenceStats:
    """max |div u|, mean |div u| and max |div u| / (max|u| / min h) on the grid."""
    div = np.abs(divergence(velocity, spacing))
    speed = float(
        np.sqrt((np.asarray(velocity, dtype=np.float64) ** 2).sum(axis=-1)).max(initial=0.0)
    )
    h = float(np.min(spacing))
    mx = float(div.max(initial=0.0))
    return DivergenceStats(
        mx, float(div.mean()) if div.size else 0.0, mx * h / speed if speed > 0 else 0.0
    )
