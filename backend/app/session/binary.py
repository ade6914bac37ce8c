"""Binary streamline batches of the live session (layout: ``shared/schema/session-binary.md``).

Every field is little-endian; the header is 24 bytes plus one uint32 per line, so the
Float32 arrays that follow start at a multiple of 4::

    offset  type        field
    0       uint8[4]    magic  b"JFSB"
    4       uint16      version (1)
    6       uint8       dim (2 or 3)
    7       uint8       pass (0 coarse, 1 full)
    8       uint32      revision
    12      uint32      batch index within the revision (0, 1, ...; over both passes)
    16      uint32      first line: index of this batch's first line within its pass
    20      uint32      line count L
    24      uint32[L]   vertex count k_j of each line
    ...     float32[V*dim]  positions, line after line, x y [z] per vertex (V = sum k_j)
    ...     float32[V]      speeds |u| per vertex, same order
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

MAGIC = b"JFSB"
VERSION = 1
PASS_CODES = {"coarse": 0, "full": 1}
PASS_NAMES = {code: name for name, code in PASS_CODES.items()}
UINT32_MAX = 2**32 - 1

_HEADER = struct.Struct("<4sHBBIIII")
HEADER_BYTES = _HEADER.size  # 24


class DecodedBatch(NamedTuple):
    """A decoded batch; ``lines[j]`` is ``(points (k_j, dim), speeds (k_j,))``, float32."""

    version: int
    dim: int
    kind: str
    revision: int
    batch: int
    first_line: int
    lines: list


def encoded_size(vertex_counts: Sequence[int], dim: int) -> int:
    """Bytes of a batch with these vertex counts: 24 + 4 L + 4 V (dim + 1)."""
    return HEADER_BYTES + 4 * len(vertex_counts) + 4 * int(sum(vertex_counts)) * (dim + 1)


def _check_uint32(name: str, value: int) -> int:
    if isinstance(value, bool) or int(value) != value or not 0 <= value <= UINT32_MAX:
        raise ValueError(f"{name} must be an integer in [0, {UINT32_MAX}], got {value!r}")
    return int(value)


def encode_batch(
    *, revision: int, batch: int, first_line: int, kind: str, dim: int, lines: Sequence
) -> bytes:
    """Pack streamlines into one binary frame.

    Parameters
    ----------
    revision, batch, first_line : int
        Header fields, each in [0, 2**32 - 1].
    kind : {"coarse", "full"}
    dim : {2, 3}
    lines : sequence
        Objects with ``points`` (k, dim) and ``speeds`` (k,) (``Streamline``), or
        ``(points, speeds)`` pairs.

    Returns
    -------
    bytes
        ``encoded_size(k, dim)`` bytes.
    """
    if kind not in PASS_CODES:
        raise ValueError(f"kind must be one of {tuple(PASS_CODES)}, got {kind!r}")
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    pairs = [(line.points, line.speeds) if hasattr(line, "points") else line for line in lines]
    points = [np.asarray(p, dtype="<f4").reshape(-1, dim) for p, _ in pairs]
    speeds = [np.asarray(s, dtype="<f4").reshape(-1) for _, s in pairs]
    for j, (p, s) in enumerate(zip(points, speeds)):
        if p.shape[0] != s.shape[0]:
            raise ValueError(f"lines[{j}] has {p.shape[0]} points but {s.shape[0]} speeds")
    counts = np.array([p.shape[0] for p in points], dtype="<u4")
    header = _HEADER.pack(
        MAGIC,
        VERSION,
        dim,
        PASS_CODES[kind],
        _check_uint32("revision", revision),
        _check_uint32("batch", batch),
        _check_uint32("first_line", first_line),
        len(points),
    )
    empty = np.zeros(0, dtype="<f4")
    body = [
        counts.tobytes(),
        np.concatenate(points).tobytes() if points else empty.tobytes(),
        np.concatenate(speeds).tobytes() if speeds else empty.tobytes(),
    ]
    return header + b"".join(body)


def decode_batch(data: bytes) -> DecodedBatch:
    """Unpack a frame made by :func:`encode_batch`.

    Raises
    ------
    ValueError
        Wrong magic, unknown version, dim or pass, or a length that does not
        match the header.
    """
    if len(data) < HEADER_BYTES:
        raise ValueError(f"data must hold at least {HEADER_BYTES} bytes, got {len(data)}")
    magic, version, dim, code, revision, batch, first_line, count = _HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ValueError(f"data must start with {MAGIC!r}, got {magic!r}")
    if version != VERSION:
        raise ValueError(f"unsupported batch version {version}")
    if dim not in (2, 3) or code not in PASS_NAMES:
        raise ValueError(f"bad header: dim {dim}, pass {code}")
    if len(data) < HEADER_BYTES + 4 * count:
        raise ValueError(f"data is {len(data)} bytes, too short for {count} lines")
    counts = np.frombuffer(data, dtype="<u4", count=count, offset=HEADER_BYTES).astype(np.int64)
    total = int(counts.sum())
    if len(data) != encoded_size(counts.tolist(), dim):
        raise ValueError(
            f"data is {len(data)} bytes, the header says {encoded_size(counts.tolist(), dim)}"
        )
    start = HEADER_BYTES + 4 * count
    positions = np.frombuffer(data, dtype="<f4", count=total * dim, offset=start).reshape(
        total, dim
    )
    speeds = np.frombuffer(data, dtype="<f4", count=total, offset=start + 4 * total * dim)
    ends = np.cumsum(counts)
    lines = [(positions[e - k : e], speeds[e - k : e]) for k, e in zip(counts, ends)]
    return DecodedBatch(version, dim, PASS_NAMES[code], revision, batch, first_line, lines)
