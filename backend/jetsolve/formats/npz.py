"""NPZ: our own numpy archive (format_version 1).

Keys: ``velocity`` float32 (NX, NY, [NZ,] d) in 'ij' order, ``bounds_min`` and
``bounds_max`` (d,), ``sampling`` = "cell", ``format_version`` = 1,
``up_axis``, ``handedness`` and ``units`` (strings).

The reader also accepts arrays stored (NZ, NY, NX, 3) when the archive says
``axis_order = "zyx"`` (the usual order of C and VTK code); an archive that is
not ours and does not say its axis order is refused, because a (7, 5, 3, 3)
array reads equally well both ways.

Sizes are checked before anything is decompressed (an archive of a few kilobytes can inflate
to gigabytes): the velocity's sample count from its ``.npy`` header against ``max_samples``,
and every member's inflated size from the zip's central directory.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField

__all__ = ["FORMAT_VERSION", "AXIS_ORDERS", "MAX_SAMPLES", "write_npz", "read_npz"]

FORMAT_VERSION = 1
AXIS_ORDERS = ("xyz", "zyx")
#: Most grid samples the grid readers (NPZ, VTI) take unless told otherwise: a 256^3 grid.
MAX_SAMPLES = 256**3
#: Largest inflated size of another member the reader reads (a few numbers or a string).
MAX_SMALL_MEMBER_BYTES = 64 * 1024
#: The members read besides the velocity (others are never decompressed).
SMALL_MEMBERS = (
    "bounds_min",
    "bounds_max",
    "sampling",
    "axis_order",
    "format_version",
    "up_axis",
    "handedness",
    "units",
)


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


def _check_sizes(path: Path, max_samples: int | None) -> None:
    """Refuse, before decompressing, a velocity of more samples or members of more bytes."""
    if not zipfile.is_zipfile(path):
        return  # np.load says what it is
    # the velocity's largest legitimate size: 3 float64 components a sample, and its header
    most_bytes = None if max_samples is None else 3 * 8 * max_samples + 65536
    with zipfile.ZipFile(path) as archive:
        for info in archive.infolist():
            key = info.filename.removesuffix(".npy")  # numpy reads a member by either name
            if key not in ("velocity", *SMALL_MEMBERS):
                continue
            most = MAX_SMALL_MEMBER_BYTES if key != "velocity" else most_bytes
            if most is not None and info.file_size > most:
                raise ValueError(
                    f"{path}: {info.filename} inflates to {info.file_size:,} bytes; "
                    f"the limit is {most:,}"
                )
            if key != "velocity":
                continue
            with archive.open(info) as member:  # inflates the header's few bytes only
                version = np.lib.format.read_magic(member)
                read_header = (
                    np.lib.format.read_array_header_1_0
                    if version == (1, 0)
                    else np.lib.format.read_array_header_2_0
                )
                shape, _, dtype = read_header(member)
            samples = math.prod(shape[:-1]) if len(shape) > 1 else math.prod(shape)
            if max_samples is not None and samples > max_samples:
                raise ValueError(
                    f"{path}: velocity of shape {shape} holds {samples:,} samples; "
                    f"the limit is {max_samples:,}"
                )
            if most_bytes is not None and math.prod(shape) * dtype.itemsize > most_bytes:
                raise ValueError(
                    f"{path}: velocity of shape {shape} and type {dtype} takes "
                    f"{math.prod(shape) * dtype.itemsize:,} bytes; the limit is {most_bytes:,}"
                )


def read_npz(
    path, *, axis_order: str | None = None, max_samples: int | None = MAX_SAMPLES
) -> ImportedField:
    """Read an NPZ velocity grid.

    Parameters
    ----------
    path : str or path-like
    axis_order : {"xyz", "zyx"}, optional
        Overrides the archive's ``axis_order`` entry; needed for archives that
        are not ours and do not say.
    max_samples : int or None
        Most grid samples taken (None: no limit); checked before decompressing.

    Raises
    ------
    ValueError
        Missing arrays, unknown axis order or sampling, ambiguous layout, too many samples.
    """
    _check_sizes(Path(path), max_samples)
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
