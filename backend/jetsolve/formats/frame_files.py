"""Frames by file extension: NPZ (our archive), OpenVDB and VTI (VTK ImageData)."""

from __future__ import annotations

from pathlib import Path

from jetsolve.formats.frame import Frame, read_npz_frame, write_npz_frame
from jetsolve.formats.vdb_frame import read_vdb_frame, write_vdb_frame
from jetsolve.formats.vti_frame import read_vti_frame, write_vti_frame

__all__ = ["FRAME_FORMATS", "read_frame", "write_frame"]

_READERS = {".npz": read_npz_frame, ".vdb": read_vdb_frame, ".vti": read_vti_frame}
_WRITERS = {".npz": write_npz_frame, ".vdb": write_vdb_frame, ".vti": write_vti_frame}
#: Extensions a frame is read from and written to.
FRAME_FORMATS = tuple(_READERS)


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        raise ValueError(
            f"{path}: frames are read and written as {', '.join(FRAME_FORMATS)}, "
            f"not {suffix or 'a file without an extension'}"
        )
    return suffix


def read_frame(path, *, max_samples: int | None = None) -> Frame:
    """Read a frame (velocity and/or scalars such as density) by the file's extension.

    ``max_samples`` bounds the grid of NPZ and VTI files before they are decompressed (None:
    no limit; VDB files are read whole by OpenVDB).
    """
    path = Path(path)
    suffix = _suffix(path)
    if suffix == ".vdb":
        return read_vdb_frame(path)
    return _READERS[suffix](path, max_samples=max_samples)


def write_frame(path, frame: Frame) -> None:
    """Write ``frame`` in the format of the file's extension."""
    path = Path(path)
    _WRITERS[_suffix(path)](path, frame)
