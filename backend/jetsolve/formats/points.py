"""Point sets to move with a flow: PLY (plyfile) and Wavefront OBJ meshes and point clouds.

Only vertex positions and normals change; every other record of the file (faces, colours,
texture coordinates, comments, other PLY elements and properties) is written back as it was
read, in the same encoding (PLY ASCII or binary).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from plyfile import PlyData, PlyElement

__all__ = ["POINT_FORMATS", "PointSet", "read_points", "write_points"]

POINT_FORMATS = (".ply", ".obj")


@dataclass
class PointSet:
    """Vertex positions (m, 3), normals (m, 3) or None, and what is needed to write the rest."""

    positions: np.ndarray
    normals: np.ndarray | None
    kind: str  # "ply" or "obj"
    source: object  # PlyData, or the OBJ's lines


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in POINT_FORMATS:
        raise ValueError(
            f"{path}: point sets are read from {' or '.join(POINT_FORMATS)}, not "
            f"{suffix or 'a file without an extension'}"
        )
    return suffix


def _read_ply(path: Path) -> PointSet:
    try:
        data = PlyData.read(str(path))
    except Exception as exc:  # plyfile raises several types for malformed files
        raise ValueError(f"{path}: not a readable PLY file ({exc})") from None
    if "vertex" not in data:
        raise ValueError(f"{path}: the PLY file has no 'vertex' element")
    vertex = data["vertex"].data
    names = vertex.dtype.names or ()
    missing = [c for c in ("x", "y", "z") if c not in names]
    if missing:
        raise ValueError(f"{path}: the vertices have no {', '.join(missing)} property")
    positions = np.stack([np.asarray(vertex[c], dtype=float) for c in ("x", "y", "z")], axis=1)
    normals = None
    if all(c in names for c in ("nx", "ny", "nz")):
        normals = np.stack([np.asarray(vertex[c], dtype=float) for c in ("nx", "ny", "nz")], 1)
    return PointSet(positions, normals, "ply", data)


def _floats(parts: list[str], path: Path, number: int) -> list[float]:
    try:
        return [float(v) for v in parts]
    except ValueError:
        raise ValueError(f"{path}, line {number}: not a number in {' '.join(parts)!r}") from None


def _read_obj(path: Path) -> PointSet:
    try:
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable OBJ file ({exc})") from None
    positions, normals = [], []
    for number, line in enumerate(lines, 1):
        parts = line.split()
        if parts[:1] == ["v"]:
            if len(parts) < 4:
                raise ValueError(f"{path}, line {number}: a vertex needs x y z")
            positions.append(_floats(parts[1:4], path, number))
        elif parts[:1] == ["vn"]:
            if len(parts) < 4:
                raise ValueError(f"{path}, line {number}: a normal needs x y z")
            normals.append(_floats(parts[1:4], path, number))
    if not positions:
        raise ValueError(f"{path}: the OBJ file has no vertices ('v' records)")
    return PointSet(np.array(positions), np.array(normals) if normals else None, "obj", lines)


def read_points(path) -> PointSet:
    """Read the vertices (and normals) of a PLY or OBJ file."""
    path = Path(path)
    points = _read_ply(path) if _suffix(path) == ".ply" else _read_obj(path)
    if not np.all(np.isfinite(points.positions)):
        raise ValueError(f"{path}: a vertex position is NaN or infinite")
    return points


def _write_ply(path: Path, points: PointSet) -> None:
    data: PlyData = points.source
    vertex = data["vertex"].data.copy()
    for k, c in enumerate(("x", "y", "z")):
        vertex[c] = points.positions[:, k]
    if points.normals is not None:
        for k, c in enumerate(("nx", "ny", "nz")):
            vertex[c] = points.normals[:, k]
    element = PlyElement.describe(vertex, "vertex")
    elements = [element if e.name == "vertex" else e for e in data.elements]
    out = PlyData(
        elements,
        text=data.text,
        byte_order=data.byte_order,
        comments=list(data.comments),
        obj_info=list(data.obj_info),
    )
    out.write(str(path))


def _write_obj(path: Path, points: PointSet) -> None:
    out, v, n = [], 0, 0
    for line in points.source:
        parts = line.split()
        if parts[:1] == ["v"]:
            x, y, z = points.positions[v]
            extra = " ".join(parts[4:])
            out.append(f"v {x:.9g} {y:.9g} {z:.9g}" + (f" {extra}" if extra else "") + "\n")
            v += 1
        elif parts[:1] == ["vn"] and points.normals is not None:
            x, y, z = points.normals[n]
            out.append(f"vn {x:.9g} {y:.9g} {z:.9g}\n")
            n += 1
        else:
            out.append(line)
    path.write_text("".join(out), encoding="utf-8")


def write_points(path, points: PointSet) -> None:
    """Write ``points`` in the format it was read from, with its positions and normals."""
    path = Path(path)
    if _suffix(path) != f".{points.kind}":
        raise ValueError(
            f"{path}: a point set read from .{points.kind} is written as .{points.kind}"
        )
    (_write_ply if points.kind == "ply" else _write_obj)(path, points)
