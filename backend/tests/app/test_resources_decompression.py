"""Decompression bombs: NPZ and VTI files are refused on their declared sizes, before inflating.

The bombs are genuine (a reader that trusted them would inflate 800 MB); they are built from
one compressed block repeated, so that making them takes no time. The refusals are shown to
come before any allocation by their messages and by the memory traced while reading.
"""

import io
import struct
import tracemalloc
import zlib
from pathlib import Path

import numpy as np
import pytest

from jetsolve import read_field
from jetsolve.formats.npz import MAX_SAMPLES

MIB = 1024 * 1024
#: A (406, 406, 406, 3) float32 velocity: 803 MB of zeros.
BOMB_SHAPE = (406, 406, 406, 3)
BOMB_BYTES = 406**3 * 3 * 4


def _deflated_zeros(count: int, prefix: bytes = b"") -> tuple[bytes, int]:
    """Raw deflate of ``prefix`` and ``count`` zero bytes, and the CRC-32 of the whole.

    After a full flush the compressor starts afresh, so every MiB of zeros deflates to the
    same bytes: they are compressed once and repeated.
    """
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    head = c.compress(prefix) + c.flush(zlib.Z_FULL_FLUSH)
    block = c.compress(b"\0" * MIB) + c.flush(zlib.Z_FULL_FLUSH)
    whole, rest = divmod(count, MIB)
    tail = c.compress(b"\0" * rest) + c.flush()
    crc = zlib.crc32(prefix)
    zeros = b"\0" * (16 * MIB)
    for start in range(0, count, len(zeros)):
        crc = zlib.crc32(zeros[: min(len(zeros), count - start)], crc)
    return head + block * whole + tail, crc


def _zip(members: list[tuple[str, bytes, int, int, int]]) -> bytes:
    """A zip of (name, data as stored, CRC-32, inflated size, method 8 deflate or 0 stored)."""
    out, directory = io.BytesIO(), io.BytesIO()
    for name, data, crc, size, method in members:
        offset = out.tell()
        encoded = name.encode()
        fields = (20, 0, method, 0, 0, crc, len(data), size, len(encoded), 0)
        out.write(struct.pack("<IHHHHHIIIHH", 0x04034B50, *fields) + encoded + data)
        directory.write(
            struct.pack("<IH", 0x02014B50, 20)
            + struct.pack("<HHHHHIIIHHHHHII", *fields[:9], 0, 0, 0, 0, 0, offset)
            + encoded
        )
    start = out.tell()
    out.write(directory.getvalue())
    n = len(members)
    out.write(struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, n, n, len(directory.getvalue()), start, 0))
    return out.getvalue()


def _stored_npy(name: str, value: np.ndarray) -> tuple[str, bytes, int, int, int]:
    buf = io.BytesIO()
    np.save(buf, value)
    data = buf.getvalue()
    return f"{name}.npy", data, zlib.crc32(data), len(data), 0


def _npy_header(shape: tuple) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": "<f4", "fortran_order": False, "shape": shape}
    )
    return buf.getvalue()


def _box() -> list:
    return [
        _stored_npy("bounds_min", np.full(3, -1.0)),
        _stored_npy("bounds_max", np.full(3, 1.0)),
        _stored_npy("format_version", np.array(1)),
    ]


@pytest.fixture(scope="module")
def npz_bomb(tmp_path_factory) -> Path:
    header = _npy_header(BOMB_SHAPE)
    data, crc = _deflated_zeros(BOMB_BYTES, prefix=header)
    path = tmp_path_factory.mktemp("bombs") / "bomb.npz"
    path.write_bytes(_zip([("velocity.npy", data, crc, len(header) + BOMB_BYTES, 8), *_box()]))
    return path


def _refusal_and_peak(path: Path, format: str) -> tuple[str, int]:
    tracemalloc.start()
    try:
        with pytest.raises(ValueError) as refused:
            read_field(path, format=format)
        return str(refused.value), tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_an_npz_bomb_is_refused_on_its_declared_size(npz_bomb: Path) -> None:
    assert npz_bomb.stat().st_size < MIB
    message, peak = _refusal_and_peak(npz_bomb, "npz")
    most = 3 * 8 * MAX_SAMPLES + 65536
    assert (
        f"velocity.npy inflates to {len(_npy_header(BOMB_SHAPE)) + BOMB_BYTES:,} bytes" in message
    )
    assert f"the limit is {most:,}" in message
    assert peak < 4 * MIB, "nothing was inflated"


def test_an_npz_bomb_upload_answers_422_naming_the_limit(fields_api, npz_bomb: Path) -> None:
    answer = fields_api.post("/api/fields?format=npz", content=npz_bomb.read_bytes())
    assert answer.status_code == 422
    assert "velocity.npy inflates to" in answer.json()["detail"]["message"]


def test_an_npz_velocity_is_refused_on_its_header_shape(tmp_path: Path) -> None:
    # the member is small, but its header asks for a 400 MB array
    header = _npy_header((300, 300, 300, 3))
    body = header + b"\0" * 1024
    member = ("velocity.npy", body, zlib.crc32(body), len(body), 0)
    path = tmp_path / "shape.npz"
    path.write_bytes(_zip([member, *_box()]))
    message, peak = _refusal_and_peak(path, "npz")
    assert f"holds {300**3:,} samples; the limit is {MAX_SAMPLES:,}" in message
    assert peak < 4 * MIB


def test_an_npz_member_besides_the_velocity_is_refused_when_large(tmp_path: Path) -> None:
    header = _npy_header((100 * MIB,))
    data, crc = _deflated_zeros(100 * MIB, prefix=header)
    velocity = _stored_npy("velocity", np.zeros((2, 2, 2, 3), np.float32))
    bounds = ("bounds_min.npy", data, crc, len(header) + 100 * MIB, 8)
    path = tmp_path / "bounds.npz"
    path.write_bytes(_zip([velocity, bounds, *_box()[1:]]))
    message, _ = _refusal_and_peak(path, "npz")
    assert f"bounds_min.npy inflates to {len(header) + 100 * MIB:,} bytes" in message


def _vti(extent: int, blocks: int, block_bytes: int) -> bytes:
    """A VTI whose zlib-compressed velocity (appended, raw) is ``blocks`` blocks of zeros."""
    compressed = zlib.compress(b"\0" * block_bytes, 9)
    header = np.array([blocks, block_bytes, block_bytes] + [len(compressed)] * blocks, "<u8")
    whole = f"0 {extent - 1} 0 {extent - 1} 0 {extent - 1}"
    xml = (
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" '
        'byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">\n'
        f'<ImageData WholeExtent="{whole}" Origin="0 0 0" Spacing="1 1 1">\n'
        f'<Piece Extent="{whole}"><PointData Vectors="velocity">\n'
        '<DataArray type="Float32" Name="velocity" NumberOfComponents="3" format="appended" '
        'offset="0"/>\n</PointData><CellData/></Piece></ImageData>\n'
        '<AppendedData encoding="raw">\n_'
    )
    return (
        xml.encode() + header.tobytes() + compressed * blocks + b"\n</AppendedData>\n</VTKFile>\n"
    )


def test_a_vti_extent_over_the_sample_limit_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "extent.vti"
    path.write_bytes(_vti(406, 48, 16 * MIB))
    assert path.stat().st_size < MIB
    message, peak = _refusal_and_peak(path, "vti")
    assert f"holds {406**3:,} points; the limit is {MAX_SAMPLES:,}" in message
    assert peak < 4 * MIB


def test_vti_blocks_inflating_past_the_extent_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "blocks.vti"
    path.write_bytes(_vti(10, 48, 16 * MIB))  # 1000 points, blocks of 800 MB
    message, peak = _refusal_and_peak(path, "vti")
    assert f"inflates to {48 * 16 * MIB:,} bytes; the extent holds {1000 * 3 * 4:,}" in message
    assert peak < 4 * MIB


def test_a_vti_within_its_extent_still_reads(tmp_path: Path) -> None:
    path = tmp_path / "fine.vti"
    path.write_bytes(_vti(10, 1, 1000 * 3 * 4))
    assert read_field(path, format="vti").velocity.shape == (10, 10, 10, 3)
