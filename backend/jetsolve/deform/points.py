"""Point sets (particle caches, mesh vertices) moved forward by a flow (thesis 7.5)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from jetsolve.deform.flow import TimeField, flow_map

__all__ = ["deform_points"]


def deform_points(
    field: TimeField,
    points,
    time: float,
    steps: int = 16,
    *,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> np.ndarray:
    """Where each point is after flowing for the edit time ``time``; shape (m, d)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or not np.all(np.isfinite(pts)):
        raise ValueError("points must be an (m, d) array of finite numbers")
    return flow_map(
        field, pts, float(time), steps, should_stop=should_stop, progress=progress
    ).points
