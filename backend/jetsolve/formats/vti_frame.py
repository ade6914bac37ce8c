"""Simulation frames in VTI (VTK XML ImageData): the velocity and named scalars together.

Written as point data on cell centres, as velocity grids are (:mod:`.vti`): ``velocity``
(Float32, 3 components; a 2D frame is one Z layer with z = 0 and the ``JetfieldDim`` marker)
and one Float32 one-component array per scalar, under the scalar's name.

Read from the point data, or from the cell data when the point data holds no array of a frame:
the velocity is the 3-component array the section names as its ``Vectors`` (else ``velocity``,
``vel``, the first 3-component one), every one-component array is a scalar of its name, and
arrays of other component counts (tensors, colours) are not part of a frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jetsolve.formats.frame import Frame
from jetsolve.formats.npz import MAX_SAMPLES
from jetsolve.formats.vti import _pick, _vtk_order, encode_vti_arrays, open_vti

__all__ = ["VELOCITY_NAME", "read_vti_frame", "write_vti_frame"]

#: The name the velocity is written under.
VELOCITY_NAME = "velocity"


def write_vti_frame(path, frame: Frame, encoding: str = "appended") -> None:
    """Write ``frame`` as a VTI of point arrays: ``velocity`` and one array per scalar."""
    if VELOCITY_NAME in frame.scalars:
        raise ValueError(f"{path}: a scalar may not be named {VELOCITY_NAME!r} in a VTI frame")
    arrays = []
    if frame.velocity is not None:
        v = np.asarray(frame.velocity, dtype=np.float32)
        if frame.dim == 2:
            v = np.concatenate([v, np.zeros((*v.shape[:2], 1), v.dtype)], axis=-1)
        arrays.append((VELOCITY_NAME, _vtk_order(v, frame.dim)))
    for name, values in frame.scalars.items():
        arrays.append((name, _vtk_order(np.asarray(values), frame.dim)))
    vectors = VELOCITY_NAME if frame.velocity is not None else None
    data = encode_vti_arrays(
        frame.resolution, frame.bounds_min, frame.spacing, arrays, vectors, encoding
    )
    Path(path).write_bytes(data)


def _frame_arrays(section):
    """The velocity element (or None) and the one-component elements of a data section."""
    if section is None:
        return None, []
    velocity = _pick(section, None)
    scalars = [
        el for el in section.findall("DataArray") if el.get("NumberOfComponents", "1") == "1"
    ]
    return velocity, scalars


def read_vti_frame(path, *, max_samples: int | None = MAX_SAMPLES) -> Frame:
    """Read a frame (velocity and/or scalars such as density) from a VTI file.

    ``max_samples`` bounds the extent's grid points (None: no limit), checked before anything
    is decompressed.
    """
    vti = open_vti(path, max_samples)
    location = "point"
    velocity_el, scalar_els = _frame_arrays(vti.piece.find("PointData"))
    if velocity_el is None and not scalar_els:
        location = "cell"
        velocity_el, scalar_els = _frame_arrays(vti.piece.find("CellData"))
    if velocity_el is None and not scalar_els:
        raise ValueError(
            f"{path}: no velocity (a 3-component array) and no scalar (a 1-component array such "
            "as density) in the point or cell data"
        )
    two_d = vti.marked_2d()
    d = 2 if two_d else 3
    box = None
    velocity = None
    if velocity_el is not None:
        v, lo, hi = vti.grid_array(velocity_el, location)
        velocity = v[:, :, 0, :2] if two_d else v
        box = (lo[:d], hi[:d])
    scalars = {}
    for el in scalar_els:
        name = el.get("Name") or f"scalar{len(scalars)}"
        if name in scalars:
            raise ValueError(f"{path}: two arrays are named {name!r}")
        s, lo, hi = vti.grid_array(el, location)
        scalars[name] = s[:, :, 0, 0] if two_d else s[..., 0]
        box = box or (lo[:d], hi[:d])
    try:
        return Frame(box[0], box[1], velocity, scalars)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
