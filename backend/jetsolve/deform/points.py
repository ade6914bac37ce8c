"""Point sets (particle caches, mesh vertices) moved forward by a flow (thesis 7.5).

Normals move with the inverse transpose of the flow's Jacobian, so a deformed mesh still
shades right. A 2D flow moves x and y and leaves z as it is.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from jetsolve.deform.flow import TimeField, flow_map

__all__ = ["deform_points", "move_vertices"]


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


def move_vertices(
    field: TimeField,
    positions: np.ndarray,
    normals: np.ndarray | None,
    time: float,
    steps: int = 16,
    *,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Vertices (m, 3) and their normals (m, 3) or None after the flow; 2D flows keep z."""
    d = field.dim
    moved = flow_map(
        field, positions[:, :d], float(time), steps, should_stop=should_stop, progress=progress
    )
    out = np.array(positions, dtype=float)
    out[:, :d] = moved.points
    if normals is None:
        return out, None
    jac = np.broadcast_to(np.eye(3), (len(positions), 3, 3)).copy()
    jac[:, :d, :d] = moved.jacobian
    turned = np.linalg.solve(np.swapaxes(jac, 1, 2), normals[:, :, None])[:, :, 0]  # Q^-T n
    length = np.linalg.norm(turned, axis=1, keepdims=True)
    return out, np.divide(turned, length, out=np.zeros_like(turned), where=length > 0)
