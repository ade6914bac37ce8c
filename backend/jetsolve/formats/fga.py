"""FGA: Unreal Engine's text vector field (Cascade / Niagara "Fluid Grid ASCII").

Comma-separated tokens: ``SizeX,SizeY,SizeZ``, then the box's min x, y, z,
then its max x, y, z, then ``3 N`` floats, X fastest, then Y, then Z.  Written
the usual way: one triple per line, each line ending with a comma::

    7,5,3,
    -100,0,-100,
    100,200,300,
    0.25,-1.5,0.125,
    ...

Unreal refuses sizes above :data:`MAX_SIZE` and stores the values as half
floats; :func:`fga_warnings` says when either bites.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField

__all__ = [
    "MAX_SIZE",
    "HALF_MAX",
    "HALF_TOLERANCE",
    "ROWS_PER_CHUNK",
    "fga_warnings",
    "write_fga",
    "read_fga",
]

#: Unreal's limit per axis.
MAX_SIZE = 128
#: Largest finite half float.
HALF_MAX = 65504.0
#: Relative (to max |u|) half-float round-trip error above which we warn.
HALF_TOLERANCE = 1e-3
#: Voxel rows formatted per chunk (bounds the size of the text held at once).
ROWS_PER_CHUNK = 1 << 15


def fga_warnings(velocity: np.ndarray) -> list[str]:
    """Warnings for Unreal: sizes past 128 and precision lost to half floats."""
    out = []
    size = list(velocity.shape[:3])
    if max(size) > MAX_SIZE:
        out.append(
            f"FGA size {'x'.join(map(str, size))} exceeds Unreal's limit of {MAX_SIZE} per axis: "
            f"resample to at most {MAX_SIZE}"
        )
    peak = float(np.abs(velocity).max(initial=0.0))
    if peak > HALF_MAX:
        out.append(
            f"values up to {peak:.3g} overflow Unreal's half floats (max {HALF_MAX:g}): normalise "
            "the field"
        )
    elif peak > 0:
        err = float(np.abs(velocity.astype(np.float16).astype(np.float32) - velocity).max())
        if err > HALF_TOLERANCE * peak:
            out.append(
                f"half floats lose precision on this field (round-trip error {err / peak:.1e} of "
                f"max |u| = {peak:.3g}): normalise the field"
            )
    return out


def write_fga(path, grid: ExportGrid) -> None:
    """Write ``grid`` (3D) to ``path`` as text."""
    v = grid.velocity
    if v.ndim != 4 or v.shape[-1] != 3:
        raise ValueError(f"FGA needs a 3D grid (NX, NY, NZ, 3), got {v.shape}")
    rows = np.ascontiguousarray(np.transpose(v, (2, 1, 0, 3))).reshape(-1, 3).astype(np.float64)
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(str(s) for s in v.shape[:3]) + ",\n")
        for corner in (grid.bounds_min, grid.bounds_max):
            fh.write("".join(f"{float(c):.9g}," for c in corner) + "\n")
        for start in range(0, len(rows), ROWS_PER_CHUNK):
            chunk = rows[start : start + ROWS_PER_CHUNK]
            fh.write(("%.9g,%.9g,%.9g,\n" * len(chunk)) % tuple(chunk.ravel()))


def read_fga(path) -> ImportedField:
    """Read an FGA file (any whitespace around the commas)."""
    text = Path(path).read_text(encoding="ascii", errors="strict")
    tokens = [t for t in text.replace(",", " ").split()]
    if len(tokens) < 9:
        raise ValueError(
            f"{path}: an FGA file starts with 9 numbers (sizes, min, max), found {len(tokens)} "
            "tokens"
        )
    try:
        size = [int(t) for t in tokens[:3]]
        values = np.array(tokens[3:], dtype=np.float64)
    except ValueError as exc:
        raise ValueError(f"{path}: not an FGA file ({exc})") from None
    if min(size) < 1:
        raise ValueError(f"{path}: FGA sizes must be >= 1, got {size}")
    n = size[0] * size[1] * size[2]
    if len(values) != 6 + 3 * n:
        raise ValueError(
            f"{path}: a {'x'.join(map(str, size))} FGA file holds {3 * n} values after the "
            f"bounds, found {len(values) - 6}"
        )
    v = values[6:].reshape(size[2], size[1], size[0], 3).transpose(2, 1, 0, 3)
    return ImportedField(v, values[0:3], values[3:6], "cell", {"format": "fga"})
