"""Simulation frames in OpenVDB: FloatGrids for the scalars (``density``, ``temperature``, ...)
and one Vec3SGrid for the velocity (named ``vel``, read from ``vel`` or ``velocity``).

The work runs in the system Python's binding as for velocity grids (:mod:`.vdb`); all grids of a
frame share one linear, axis-aligned transform whose voxel (0, 0, 0) is centred at
bounds_min + h/2. Frames are 3D (VDB has no 2D grids).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from jetsolve.formats.frame import Frame
from jetsolve.formats.vdb import PRUNE_TOLERANCE, _require, _run

__all__ = ["VELOCITY_NAMES", "read_vdb_frame", "write_vdb_frame"]

#: Vec3SGrid names read as the velocity; the first is the one written.
VELOCITY_NAMES = ("vel", "velocity")


def write_vdb_frame(path, frame: Frame) -> None:
    """Write ``frame`` (3D) as one VDB file of a FloatGrid per scalar and a ``vel`` grid."""
    if frame.dim != 3:
        raise ValueError(f"{path}: VDB frames are 3D; this frame is {frame.dim}D (use .npz)")
    python = _require()
    arrays = [(name, "scalar", np.asarray(values)) for name, values in frame.scalars.items()]
    if frame.velocity is not None:
        arrays.append((VELOCITY_NAMES[0], "vector", np.asarray(frame.velocity)))
    with tempfile.TemporaryDirectory(prefix="jetfield-vdb-") as tmp:
        items = []
        for index, (name, kind, values) in enumerate(arrays):
            raw = Path(tmp) / f"{index}.f32"
            np.ascontiguousarray(values, dtype="<f4").tofile(raw)
            peak = float(np.abs(values).max(initial=0.0))
            items.append(
                {"name": name, "kind": kind, "raw": str(raw), "tolerance": PRUNE_TOLERANCE * peak}
            )
        request = {
            "path": str(Path(path).resolve()),
            "shape": list(frame.resolution),
            "voxel_size": [float(h) for h in frame.spacing],
            "origin": [float(x) for x in frame.bounds_min + 0.5 * frame.spacing],
            "arrays": items,
        }
        answer = _run("write_frame", request, python)
    if "error" in answer:
        raise ValueError(f"OpenVDB could not write {path}: {answer['error']}")


def read_vdb_frame(path) -> Frame:
    """Read every FloatGrid (a scalar each) and the velocity grid of a VDB file as one frame."""
    python = _require()
    if not Path(path).is_file():
        raise ValueError(f"{path}: no such file")
    with tempfile.TemporaryDirectory(prefix="jetfield-vdb-") as tmp:
        answer = _run("read_frame", {"path": str(Path(path).resolve()), "raw_dir": tmp}, python)
        if "error" in answer:
            raise ValueError(f"{path}: {answer['error']}")
        shape = tuple(answer["shape"])
        scalars, velocity, axes, origin = {}, None, None, None
        for grid in answer["grids"]:
            vector = grid["kind"] == "vector"
            values = np.fromfile(grid["raw"], dtype="<f4").reshape(shape + ((3,) if vector else ()))
            if vector:
                if grid["name"] not in VELOCITY_NAMES:
                    continue  # other vector grids are not part of a frame
                velocity = values
            else:
                scalars[grid["name"]] = values
            axes, origin = np.array(grid["axes"]), np.array(grid["origin"])
    if velocity is None and not scalars:
        raise ValueError(
            f"{path}: no FloatGrid and no Vec3SGrid named {' or '.join(VELOCITY_NAMES)}"
        )
    h = np.diag(axes)
    if np.any(h <= 0) or not np.allclose(axes, np.diag(h), atol=1e-12 * np.abs(axes).max()):
        raise ValueError(f"{path}: the grids' transform is not linear, axis-aligned and positive")
    lo = origin - 0.5 * h
    return Frame(lo, lo + h * np.array(shape), velocity, scalars)
