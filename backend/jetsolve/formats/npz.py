"""NPZ: our own numpy archive (format_version 1).

Keys: ``velocity`` float32 (NX, NY, [NZ,] d) in 'ij' order, ``bounds_min`` and
``bounds_max`` (d,), ``sampling`` = "cell", ``format_version`` = 1,
``up_axis``, ``handedness`` and ``units`` (strings).

The reader also accepts arrays stored (NZ, NY, NX, 3) when the archive says
``axis_order = "zyx"`` (the usual order of C and VTK code); an archive that is
not ours and does not say its axis order is refused, because a (7, 5, 3, 3)
array reads equally well both ways.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField

__all__ = ["FORMAT_VERSION", "AXIS_ORDERS", "write_npz", "read_npz"]

FORMAT_VERSION = 1
AXIS_ORDERS = ("xyz", "zyx")


def write_npz(path, grid: ExportGrid) -> None:
    """Write ``grid`` to ``path`` (a file name or a binary file object)."""
    np.savez(
        path,
        velocity=grid.velocity,
        bounds_min=grid.bounds_min,
        bounds_max=grid.bounds_max,
        sampling=np.array("cell"),
        format_version=np.array(FORMAT_VERSION),
        up_axis=np.array(grid.up_axis),
        handedness=np.array(grid.handedness),
        units=np.array(grid.units),
    )


def _string(z, key: str, default: str | None = None) -> str | None:
    return str(z[key]) if key in z.files else default


def read_npz(path, *, axis_order: str | None = None) -> ImportedField:
    """Read an NPZ velocity grid.

    Parameters
    ----------
    path : str or path-like
    axis_order : {"xyz", "zyx"}, optional
        Overrides the archive's ``axis_order`` entry; needed for archives that
        are not ours and do not say.

    Raises
    ------
    ValueError
        Missing arrays, unknown axis order or sampling, ambiguous layout.
    """
    with np.load(Path(path), allow_pickle=False) as z:
        if "velocity" not in z.files:
            raise ValueError(f"{path}: no 'velocity' array (found {sorted(z.files)})")
        v = z["velocity"]
        order = axis_order or _string(z, "axis_order")
        if order is None and "format_version" not in z.files:
            raise ValueError(
                f"{path}: velocity of shape {v.shape} without 'axis_order' or 'format_version': "
                "is it (NX, NY, NZ, 3) or (NZ, NY, NX, 3)? Add axis_order = 'xyz' or 'zyx' to the "
                "archive or pass axis_order"
            )
        order = order or "xyz"
        if order not in AXIS_ORDERS:
            raise ValueError(f"axis_order must be one of {AXIS_ORDERS}, got {order!r}")
        if v.ndim not in (3, 4) or v.shape[-1] != v.ndim - 1:
            raise ValueError(
                f"{path}: velocity must have shape (NX, NY, 2) or (NX, NY, NZ, 3) (components "
                f"last), got {v.shape}"
            )
        if order == "zyx":
            v = np.transpose(v, (*range(v.ndim - 2, -1, -1), v.ndim - 1))
        for key in ("bounds_min", "bounds_max"):
            if key not in z.files:
                raise ValueError(f"{path}: no {key!r} array: the box the samples cover is needed")
        sampling = _string(z, "sampling", "cell")
        meta = {"format": "npz", "axis_order": order}
        for key in ("up_axis", "handedness", "units", "format_version"):
            if key in z.files:
                meta[key] = z[key].item()
        return ImportedField(
            np.asarray(v, dtype=np.float64), z["bounds_min"], z["bounds_max"], sampling, meta
        )
