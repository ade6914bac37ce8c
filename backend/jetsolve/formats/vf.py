"""VF: Unity VFX Graph vector field, binary version 1.

Layout (little-endian): 4 bytes ``VF_V``; ``SizeX``, ``SizeY``, ``SizeZ`` as
uint16; then ``3 N`` float32, x, y, z interleaved per voxel, X fastest, then Y,
then Z.  The file is exactly ``10 + 12 N`` bytes.  There are no bounds: Unity
takes them from the component.  In the VFX Graph block, set the texture's
encoding to "Signed" for float data.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField

__all__ = ["MAGIC", "HEADER_BYTES", "MAX_SIZE", "encode_vf", "write_vf", "read_vf"]

MAGIC = b"VF_V"
HEADER_BYTES = 10
MAX_SIZE = 65535


def encode_vf(velocity: np.ndarray) -> bytes:
    """The file's bytes for a velocity grid of shape (NX, NY, NZ, 3)."""
    if velocity.ndim != 4 or velocity.shape[-1] != 3:
        raise ValueError(f"VF needs a 3D grid (NX, NY, NZ, 3), got {velocity.shape}")
    if max(velocity.shape[:3]) > MAX_SIZE:
        raise ValueError(
            f"VF sizes are uint16: at most {MAX_SIZE} per axis, got {list(velocity.shape[:3])}"
        )
    header = MAGIC + np.array(velocity.shape[:3], dtype="<u2").tobytes()
    return (
        header + np.ascontiguousarray(np.transpose(velocity, (2, 1, 0, 3)), dtype="<f4").tobytes()
    )


def write_vf(path, grid: ExportGrid) -> None:
    """Write ``grid`` (3D) to ``path``."""
    Path(path).write_bytes(encode_vf(grid.velocity))


def read_vf(path, *, bounds_min=None, bounds_max=None) -> ImportedField:
    """Read a VF file; bounds default to the box [-N/2, N/2] of unit voxels (VF has none)."""
    data = Path(path).read_bytes()
    if len(data) < HEADER_BYTES or data[:4] != MAGIC:
        raise ValueError(f"{path}: not a VF file (it does not start with {MAGIC!r})")
    size = np.frombuffer(data, dtype="<u2", count=3, offset=4).astype(int)
    n = int(np.prod(size))
    if len(data) != HEADER_BYTES + 12 * n:
        raise ValueError(
            f"{path}: {len(data)} bytes, a {'x'.join(map(str, size))} VF file has "
            f"{HEADER_BYTES + 12 * n}"
        )
    v = np.frombuffer(data, dtype="<f4", offset=HEADER_BYTES).reshape(size[2], size[1], size[0], 3)
    v = np.transpose(v, (2, 1, 0, 3)).astype(np.float64)
    lo = -0.5 * size if bounds_min is None else bounds_min
    hi = 0.5 * size if bounds_max is None else bounds_max
    return ImportedField(v, lo, hi, "cell", {"format": "vf", "bounds_from_file": False})
