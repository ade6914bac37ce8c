"""VTI: VTK XML ImageData, for ParaView and anything built on VTK.

Written as one piece: ``Origin`` at the first sample centre (bounds_min + h/2),
``Spacing`` h, ``Direction`` the identity, point data ``velocity`` (Float32, 3
components; a 2D grid is one Z layer with z = 0 and a field-data entry
``JetfieldDim`` = 2), plus optional point arrays (``speed``, ``vorticity``,
``divergence``...).  Encodings: ``"binary"`` (inline base64, one UInt64 byte
count before each array) or ``"appended"`` (raw bytes after the XML, same
count headers).

The reader takes point or cell data, ascii / binary / appended (raw or base64),
UInt32 or UInt64 headers, either byte order and zlib compression (what
ParaView writes by default). Sizes are checked before anything is decompressed: the
extent's sample count against ``max_samples``, and the uncompressed sizes the compressed
blocks' headers declare against what the extent holds (each block inflates no further).
"""

from __future__ import annotations

import base64
import math
import zlib
from pathlib import Path
from typing import NamedTuple
from xml.etree import ElementTree

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField
from jetsolve.formats.npz import MAX_SAMPLES

__all__ = [
    "DIM_MARKER",
    "ENCODINGS",
    "VTK_TYPES",
    "VtiImage",
    "encode_vti",
    "encode_vti_arrays",
    "open_vti",
    "read_vti",
    "write_vti",
]

ENCODINGS = ("binary", "appended")
VTK_TYPES = {
    "Float32": "f4",
    "Float64": "f8",
    "Int8": "i1",
    "UInt8": "u1",
    "Int16": "i2",
    "UInt16": "u2",
    "Int32": "i4",
    "UInt32": "u4",
    "Int64": "i8",
    "UInt64": "u8",
}
DIM_MARKER = "JetfieldDim"


def _vtk_order(arr: np.ndarray, dim: int) -> np.ndarray:
    """'ij' array (NX, NY[, NZ], c...) to VTK's point order (X fastest), flattened to (N, c)."""
    a = arr if dim == 3 else arr[:, :, None]
    a = np.transpose(a, (2, 1, 0, *range(3, a.ndim)))
    return np.ascontiguousarray(a, dtype="<f4").reshape(a.shape[0] * a.shape[1] * a.shape[2], -1)


def _point_arrays(grid: ExportGrid) -> list[tuple[str, np.ndarray]]:
    v = grid.velocity
    if grid.dim == 2:
        v = np.concatenate([v, np.zeros((*v.shape[:2], 1), v.dtype)], axis=-1)
    arrays = [(grid.grid_name, _vtk_order(v, grid.dim))]
    for name, extra in grid.extras.items():
        arrays.append((name, _vtk_order(extra, grid.dim)))
    return arrays


def _geometry(resolution, bounds_min, spacing) -> tuple[str, str, str]:
    dim = len(resolution)
    n = list(resolution) + ([1] if dim == 2 else [])
    h = list(spacing) + ([float(np.min(spacing))] if dim == 2 else [])
    origin = list(np.asarray(bounds_min) + 0.5 * np.asarray(spacing)) + ([0.0] * (dim == 2))
    extent = " ".join(f"0 {k - 1}" for k in n)
    return extent, " ".join(f"{x:.17g}" for x in origin), " ".join(f"{x:.17g}" for x in h)


def encode_vti_arrays(
    resolution,
    bounds_min,
    spacing,
    arrays: list[tuple[str, np.ndarray]],
    vectors: str | None,
    encoding: str = "binary",
) -> bytes:
    """A VTI of cell-centred point arrays: ``arrays`` are (name, (N, c) float32 in VTK order)
    pairs, ``vectors`` the name marked as the section's vectors (None: none)."""
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    extent, origin, spacing = _geometry(resolution, bounds_min, spacing)
    head = [
        '<?xml version="1.0"?>',
        '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        f'  <ImageData WholeExtent="{extent}" Origin="{origin}" Spacing="{spacing}" Direction="1 '
        '0 0 0 1 0 0 0 1">',
    ]
    if len(resolution) == 2:
        head += [
            "    <FieldData>",
            f'      <DataArray type="Int32" Name="{DIM_MARKER}" NumberOfTuples="1" '
            'format="ascii">2</DataArray>',
            "    </FieldData>",
        ]
    marked = f' Vectors="{vectors}"' if vectors else ""
    head += [f'    <Piece Extent="{extent}">', f"      <PointData{marked}>"]
    blobs, offset = [], 0
    for name, data in arrays:
        raw = data.tobytes()
        payload = np.array([len(raw)], dtype="<u8").tobytes() + raw
        attrs = f'type="Float32" Name="{name}" NumberOfComponents="{data.shape[1]}"'
        if encoding == "binary":
            head.append(
                f"        <DataArray {attrs} "
                f'format="binary">{base64.b64encode(payload).decode("ascii")}</DataArray>'
            )
        else:
            head.append(f'        <DataArray {attrs} format="appended" offset="{offset}"/>')
            blobs.append(payload)
            offset += len(payload)
    head += ["      </PointData>", "      <CellData/>", "    </Piece>", "  </ImageData>"]
    text = "\n".join(head).encode("ascii") + b"\n"
    if encoding == "appended":
        return (
            text
            + b'  <AppendedData encoding="raw">\n   _'
            + b"".join(blobs)
            + b"\n  </AppendedData>\n</VTKFile>\n"
        )
    return text + b"</VTKFile>\n"


def encode_vti(grid: ExportGrid, encoding: str = "binary") -> bytes:
    """The file's bytes; see the module docstring for the layout."""
    return encode_vti_arrays(
        grid.resolution,
        grid.bounds_min,
        grid.spacing,
        _point_arrays(grid),
        grid.grid_name,
        encoding,
    )


def write_vti(path, grid: ExportGrid, encoding: str = "binary") -> None:
    """Write ``grid`` to ``path``."""
    Path(path).write_bytes(encode_vti(grid, encoding))


# -- reading -----------------------------------------------------------------


class _Decoder:
    """Decodes DataArrays of one file (header type, byte order, compressor, appended block)."""

    def __init__(self, root, appended: bytes | None, appended_encoding: str):
        self.endian = ">" if root.get("byte_order") == "BigEndian" else "<"
        self.header = self.endian + ("u8" if root.get("header_type") == "UInt64" else "u4")
        compressor = root.get("compressor")
        if compressor not in (None, "", "vtkZLibDataCompressor"):
            raise ValueError(f"VTI compressor {compressor!r} is not supported (only zlib)")
        self.zlib = compressor == "vtkZLibDataCompressor"
        self.appended = appended
        self.appended_encoding = appended_encoding

    def _blocks(self, stream: bytes, base64_encoded: bool, max_bytes: int) -> bytes:
        """Bytes of one array from its stream (encoded text or raw bytes, from its header on)."""
        hsize = np.dtype(self.header).itemsize

        def take(count: int, at: int) -> tuple[bytes, int]:
            # ``count`` decoded bytes from ``at``; VTK encodes each header and each body separately.
            if not base64_encoded:
                return stream[at : at + count], at + count
            chars = 4 * ((count + 2) // 3)
            return base64.b64decode(stream[at : at + chars])[:count], at + chars

        if not self.zlib:
            if base64_encoded:
                first = base64.b64decode(stream[: 4 * ((hsize + 2) // 3)])
                n = int(np.frombuffer(first[:hsize], self.header, 1)[0])
                whole, _ = take(hsize + n, 0)
                return whole[hsize:]
            n = int(np.frombuffer(stream[:hsize], self.header, 1)[0])
            return stream[hsize : hsize + n]
        first, _ = take(hsize, 0)
        nblocks = int(np.frombuffer(first, self.header, 1)[0])
        header_bytes, pos = take((3 + nblocks) * hsize, 0)
        header = np.frombuffer(header_bytes, self.header, 3 + nblocks).astype(int)
        block, last, sizes = int(header[1]), int(header[2]) or int(header[1]), header[3:]
        inflated = [block] * (nblocks - 1) + [last] if nblocks else []
        if sum(inflated) > max_bytes:
            raise ValueError(
                f"VTI DataArray inflates to {sum(inflated):,} bytes; the extent holds {max_bytes:,}"
            )
        body, _ = take(int(sizes.sum()), pos)
        out, at = [], 0
        for size, most in zip(sizes, inflated):
            out.append(zlib.decompressobj().decompress(body[at : at + size], most))
            at += size
        return b"".join(out)

    def array(self, el, max_values: int) -> np.ndarray:
        """The array's values as float64 (tuples, components); at most ``max_values`` numbers."""
        vtype = el.get("type")
        if vtype not in VTK_TYPES:
            raise ValueError(f"VTI DataArray {el.get('Name')!r} has unsupported type {vtype!r}")
        dtype = np.dtype(self.endian + VTK_TYPES[vtype])
        max_bytes = max_values * dtype.itemsize
        ncomp = int(el.get("NumberOfComponents", "1"))
        fmt = el.get("format", "ascii")
        if fmt == "ascii":
            flat = np.array((el.text or "").split(), dtype=dtype)
        elif fmt == "binary":
            raw = self._blocks("".join((el.text or "").split()).encode("ascii"), True, max_bytes)
            flat = np.frombuffer(raw, dtype)
        elif fmt == "appended":
            if self.appended is None:
                raise ValueError("VTI DataArray refers to appended data but the file has none")
            block = self.appended[int(el.get("offset", "0")) :]
            raw = self._blocks(block, self.appended_encoding == "base64", max_bytes)
            flat = np.frombuffer(raw, dtype)
        else:
            raise ValueError(f"VTI DataArray format {fmt!r} is not supported")
        return flat.astype(np.float64).reshape(-1, ncomp)


def _split_appended(data: bytes) -> tuple[bytes, bytes | None, str]:
    start = data.find(b"<AppendedData")
    if start < 0:
        return data, None, "raw"
    tag_end = data.index(b">", start)
    tag = data[start : tag_end + 1].decode("ascii")
    encoding = "base64" if 'encoding="base64"' in tag else "raw"
    underscore = data.index(b"_", tag_end)
    end = data.rfind(b"</AppendedData>")
    block = data[underscore + 1 : end]
    if encoding == "base64":
        block = b"".join(block.split())
    return data[:start] + b"</VTKFile>", block, encoding


def _floats(text: str | None, n: int, name: str, default: str) -> np.ndarray:
    values = np.array((text or default).split(), dtype=float)
    if values.shape != (n,):
        raise ValueError(f"VTI {name} must hold {n} numbers, got {text!r}")
    return values


def _pick(section, name: str | None):
    if section is None:
        return None
    arrays = section.findall("DataArray")
    if name is not None:
        return next((a for a in arrays if a.get("Name") == name), None)
    wanted = section.get("Vectors")
    for candidate in (wanted, "velocity", "vel"):
        found = next((a for a in arrays if candidate and a.get("Name") == candidate), None)
        if found is not None:
            return found
    return next((a for a in arrays if a.get("NumberOfComponents") == "3"), None)


class VtiImage(NamedTuple):
    """A parsed VTI file: its one piece, the extent's geometry and the decoder of its arrays."""

    path: str
    decoder: _Decoder
    image: ElementTree.Element
    piece: ElementTree.Element
    extent: np.ndarray
    origin: np.ndarray
    spacing: np.ndarray
    points: np.ndarray  # grid points per axis

    @property
    def samples(self) -> int:
        return math.prod(max(int(k), 1) for k in self.points)

    def marked_2d(self) -> bool:
        """Whether the file says it is 2D (our ``JetfieldDim`` marker) and has one Z layer."""
        field_data = self.image.find("FieldData")
        marker = _pick(field_data, DIM_MARKER) if field_data is not None else None
        two = marker is not None and int(self.decoder.array(marker, 16)[0, 0]) == 2
        return two and int(self.points[2]) == 1

    def grid_array(self, el, location: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The array of ``el`` as (NX, NY, NZ, c) in 'ij' order, and its cells' box (lo, hi)."""
        values = self.decoder.array(el, self.samples * int(el.get("NumberOfComponents", "1")))
        if location == "point":
            n = self.points
            lo = self.origin + self.extent[0::2] * self.spacing - 0.5 * self.spacing
        else:
            n = np.maximum(self.points - 1, 1)
            lo = self.origin + self.extent[0::2] * self.spacing
        if values.shape[0] != int(np.prod(n)):
            raise ValueError(
                f"{self.path}: array {el.get('Name')!r} has {values.shape[0]} tuples, the extent "
                f"needs {int(np.prod(n))}"
            )
        v = values.reshape(n[2], n[1], n[0], values.shape[1]).transpose(2, 1, 0, 3)
        return v, lo, lo + n * self.spacing


def open_vti(path, max_samples: int | None = MAX_SAMPLES) -> VtiImage:
    """Parse a VTI file's XML and geometry; its arrays are decoded on demand.

    ``max_samples`` bounds the extent's grid points (None: no limit), checked before anything
    is decompressed.
    """
    head, appended, appended_encoding = _split_appended(Path(path).read_bytes())
    try:
        root = ElementTree.fromstring(head)
    except ElementTree.ParseError as exc:
        raise ValueError(f"{path}: not a VTK XML file ({exc})") from None
    image = root.find("ImageData")
    if root.get("type") != "ImageData" or image is None:
        raise ValueError(f"{path}: not a VTK ImageData file (type {root.get('type')!r})")
    pieces = image.findall("Piece")
    if len(pieces) != 1:
        raise ValueError(f"{path}: exactly one Piece is supported, found {len(pieces)}")
    extent = _floats(image.get("WholeExtent"), 6, "WholeExtent", "").astype(int)
    origin = _floats(image.get("Origin"), 3, "Origin", "0 0 0")
    spacing = _floats(image.get("Spacing"), 3, "Spacing", "1 1 1")
    direction = _floats(image.get("Direction"), 9, "Direction", "1 0 0 0 1 0 0 0 1")
    if not np.allclose(direction, np.eye(3).ravel()):
        raise ValueError(
            f"{path}: only the identity Direction is supported, got {direction.tolist()}"
        )
    decoder = _Decoder(root, appended, appended_encoding)
    points = extent[1::2] - extent[0::2] + 1
    vti = VtiImage(str(path), decoder, image, pieces[0], extent, origin, spacing, points)
    if max_samples is not None and vti.samples > max_samples:
        raise ValueError(
            f"{path}: the extent {extent.tolist()} holds {vti.samples:,} points; "
            f"the limit is {max_samples:,}"
        )
    return vti


def read_vti(
    path, *, name: str | None = None, max_samples: int | None = MAX_SAMPLES
) -> ImportedField:
    """Read a 3-component array of point or cell data from a VTI file.

    Parameters
    ----------
    name : str, optional
        The array to read; default the section's ``Vectors`` attribute, then
        ``velocity``, ``vel``, then the first 3-component array (point data first).
    max_samples : int or None
        Most grid points of the extent (None: no limit); checked before decompressing.
    """
    vti = open_vti(path, max_samples)
    el = _pick(vti.piece.find("PointData"), name)
    location = "point"
    if el is None:
        el, location = _pick(vti.piece.find("CellData"), name), "cell"
    if el is None:
        raise ValueError(
            f"{path}: no {'array ' + repr(name) if name else '3-component array'} in the point or "
            "cell data"
        )
    if int(el.get("NumberOfComponents", "1")) != 3:
        raise ValueError(
            f"{path}: array {el.get('Name')!r} has {el.get('NumberOfComponents', '1')} "
            "components, a velocity needs 3"
        )
    v, lo, hi = vti.grid_array(el, location)
    dim = 3
    if vti.marked_2d():
        v, lo, hi, dim = v[:, :, 0, :2], lo[:2], hi[:2], 2
    meta = {"format": "vti", "array": el.get("Name"), "location": location, "dim": dim}
    return ImportedField(v, lo, hi, "cell", meta)
