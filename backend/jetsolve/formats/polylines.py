"""Streamlines as polylines: Wavefront OBJ (``v`` and ``l`` records) and ASCII PLY.

OBJ: every point is a ``v x y z`` record (z = 0 for 2D lines), every line one
``l i1 i2 ... ik`` record with 1-based indices.  PLY: ``vertex`` elements with
``x y z speed`` and ``edge`` elements (``vertex1 vertex2``) joining
consecutive points of a line, which Blender and Houdini import as curves.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jetsolve.formats.axes import AxisPreset, map_points

__all__ = ["prepare_lines", "write_obj", "write_ply"]


def _as_3d(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"each line must have shape (k, 2) or (k, 3), got {p.shape}")
    return np.hstack([p, np.zeros((len(p), 1))]) if p.shape[1] == 2 else p


def prepare_lines(lines: Sequence, preset: AxisPreset | None = None) -> list[np.ndarray]:
    """Lines as (k, 3) arrays in the preset's axes, dropping lines of fewer than 2 points."""
    out = []
    for line in lines:
        p = _as_3d(line)
        if len(p) < 2:
            continue
        out.append(map_points(preset, p) if preset is not None else p)
    return out


def write_obj(path, lines: Sequence[np.ndarray]) -> None:
    """Write (k, 3) polylines as OBJ ``v`` / ``l`` records."""
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(f"# jetfield streamlines: {len(lines)} lines\n")
        start = 1
        for line in lines:
            fh.write("".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in line))
            fh.write("l " + " ".join(str(i) for i in range(start, start + len(line))) + "\n")
            start += len(line)


def write_ply(
    path, lines: Sequence[np.ndarray], speeds: Sequence[np.ndarray] | None = None
) -> None:
    """Write (k, 3) polylines as an ASCII PLY of vertices (x y z speed) and edges."""
    n = sum(len(line) for line in lines)
    m = sum(len(line) - 1 for line in lines)
    speeds = speeds if speeds is not None else [np.zeros(len(line)) for line in lines]
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write("ply\nformat ascii 1.0\ncomment jetfield streamlines\n")
        fh.write(
            f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\nproperty "
            "float speed\n"
        )
        fh.write(f"element edge {m}\nproperty int vertex1\nproperty int vertex2\nend_header\n")
        for line, speed in zip(lines, speeds):
            fh.write(
                "".join(f"{x:.9g} {y:.9g} {z:.9g} {s:.9g}\n" for (x, y, z), s in zip(line, speed))
            )
        start = 0
        for line in lines:
            fh.write("".join(f"{i} {i + 1}\n" for i in range(start, start + len(line) - 1)))
            start += len(line)
