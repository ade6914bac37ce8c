"""The compact particle file ``.jetz``: a zip of a JSON header and raw little-endian arrays.

A lattice layout stores its origin, spacing and shape once, a scattered one its positions
quantised to unsigned integers over their bounding box; momenta, the trace-free matrix momenta
mu of 1-jets (d*d - 1 entries: the trace fixes the last diagonal one) and a per-particle sigma
are float32 (mantissas rounded, if asked), or float16 scaled by a power of two
(``jetz_numbers``).  Every array carries its sha256, so a reader
refuses a damaged file instead of drawing a wrong field.  The layout is documented in
docs/jetz.md; :func:`jetz_size` predicts the uncompressed size of a file before it is fitted.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from jetsolve.formats.jetz_numbers import (
    FLOAT_DTYPES,
    MANTISSA_BITS,
    MIN_MANTISSA_BITS,
    POSITION_DTYPES,
    encode_float,
    quantise_positions,
)

__all__ = [
    "JETZ_VERSION",
    "PRECISIONS",
    "Lattice",
    "JetzParticles",
    "FieldArrays",
    "JetzWritten",
    "find_lattice",
    "write_jetz",
    "read_jetz",
    "jetz_size",
]

#: The major version this module writes and the newest it reads.
JETZ_VERSION = 1
#: Additive changes (new optional header fields) bump the minor version; readers ignore them.
JETZ_MINOR = 1
PRECISIONS = ("float32", "float16")
HEADER = "header.json"
_ALLOWED_DTYPES = {"<f4", "<f2", "<u2", "<u4"}
_MAX_HEADER = 1 << 24  # a header (metadata included) beyond this is not a particle file
_DATE = (1980, 1, 1, 0, 0, 0)  # fixed member dates: the same particles give the same bytes
# The bytes zipfile adds per member (local header 30 + central entry 46, each with the name)
# and once (end of central directory), for members below 4 GiB.
_ZIP_MEMBER, _ZIP_END = 76, 22
# A float in the header is its shortest repr; a random float64 takes about this many characters.
_TYPICAL_FLOAT, _TYPICAL_ERROR = 0.12345678901234567, 1.1920928955078125e-07


@dataclass(frozen=True)
class Lattice:
    """Particle k at ``origin + index_k * spacing``, indices in 'ij' order (last axis fastest)."""

    origin: np.ndarray
    spacing: np.ndarray
    shape: tuple

    def __post_init__(self):
        origin = np.asarray(self.origin, dtype=float).reshape(-1)
        spacing = np.asarray(self.spacing, dtype=float).reshape(-1)
        shape = tuple(int(s) for s in self.shape)
        d = origin.size
        if d not in (2, 3) or spacing.shape != (d,) or len(shape) != d or min(shape) < 1:
            raise ValueError(f"no 2D or 3D lattice: shape {list(shape)} and {d} origin entries")
        if not np.all(np.isfinite(origin)) or not np.all(spacing > 0) or np.isinf(spacing).any():
            raise ValueError(f"lattice origin must be finite and spacing > 0, got {spacing}")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "spacing", spacing)
        object.__setattr__(self, "shape", shape)

    @property
    def count(self) -> int:
        return math.prod(self.shape)

    def positions(self) -> np.ndarray:
        """(count, d) positions in 'ij' order."""
        axes = [o + np.arange(n) * h for o, h, n in zip(self.origin, self.spacing, self.shape)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


class FieldArrays(NamedTuple):
    """The arguments of ``JetField(**arrays._asdict())``."""

    positions: np.ndarray
    momenta: np.ndarray
    mu: np.ndarray | None
    sigma: np.ndarray
    a: float


@dataclass(frozen=True)
class JetzParticles:
    """A particle set as a .jetz file holds it.

    Parameters
    ----------
    momenta : array_like, shape (n, d)
    a : float
        Kernel blend in [0, 1].
    sigma : float or array_like, shape (n,)
        One kernel size (> 0) for every particle, or one each.
    mu : array_like, shape (n, d, d), optional
        Matrix momenta of 1-jets; None for 0-jets.  ``order`` is 1 when given.
    lattice : Lattice, optional
        Exactly one of ``lattice`` and ``positions``.
    positions : array_like, shape (n, d), optional
    metadata : dict
        Free-form JSON: source field, bounds of the fitted box, fit report...
    """

    momenta: np.ndarray
    a: float
    sigma: float | np.ndarray
    mu: np.ndarray | None = None
    lattice: Lattice | None = None
    positions: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        p = _finite("momenta", np.asarray(self.momenta, dtype=float))
        if p.ndim != 2 or p.shape[1] not in (2, 3):
            raise ValueError(f"momenta must have shape (n, 2) or (n, 3), got {p.shape}")
        n, d = p.shape
        if (self.lattice is None) == (self.positions is None):
            raise ValueError("give exactly one of lattice and positions")
        lat = self.lattice
        if lat is not None and (lat.origin.size != d or lat.count != n):
            raise ValueError(f"a {lat.shape} lattice for {n} particles in {d}D")
        if lat is None:
            q = _finite("positions", np.asarray(self.positions, dtype=float))
            if q.shape != (n, d):
                raise ValueError(f"positions must have shape ({n}, {d}), got {q.shape}")
            object.__setattr__(self, "positions", q)
        if self.mu is not None:
            mu = _finite("mu", np.asarray(self.mu, dtype=float))
            if mu.shape != (n, d, d):
                raise ValueError(f"mu must have shape ({n}, {d}, {d}), got {mu.shape}")
            object.__setattr__(self, "mu", mu)
        sigma = _finite("sigma", np.asarray(self.sigma, dtype=float))
        if sigma.ndim == 1 and sigma.size == n and n and np.all(sigma == sigma[0]):
            sigma = sigma[0]
        if sigma.shape not in ((), (n,)):
            raise ValueError(f"sigma must be a number or have shape ({n},), got {sigma.shape}")
        if sigma.size and float(sigma.min()) <= 0:
            raise ValueError(f"sigma must be > 0, got {float(sigma.min())}")
        if not 0.0 <= float(self.a) <= 1.0:
            raise ValueError(f"a must be in [0, 1], got {self.a}")
        if not isinstance(self.metadata, dict):
            raise ValueError(f"metadata must be a dict, got {type(self.metadata).__name__}")
        object.__setattr__(self, "momenta", p)
        object.__setattr__(self, "sigma", float(sigma) if sigma.ndim == 0 else sigma)
        object.__setattr__(self, "a", float(self.a))

    @property
    def dim(self) -> int:
        return self.momenta.shape[1]

    @property
    def count(self) -> int:
        return self.momenta.shape[0]

    @property
    def order(self) -> int:
        return 0 if self.mu is None else 1

    @property
    def layout(self) -> str:
        return "lattice" if self.lattice is not None else "scattered"

    def particle_positions(self) -> np.ndarray:
        """(n, d) positions of either layout."""
        return self.lattice.positions() if self.lattice is not None else self.positions

    def field_arrays(self) -> FieldArrays:
        """What a JetField takes: positions, momenta, mu (n, d, d) or None, sigma (n,), a."""
        sigma = np.broadcast_to(np.asarray(self.sigma, dtype=float), (self.count,)).copy()
        return FieldArrays(self.particle_positions(), self.momenta, self.mu, sigma, self.a)

    @classmethod
    def from_arrays(
        cls, positions, momenta, mu=None, sigma=1.0, a=1.0, *, metadata=None, lattice="auto"
    ) -> JetzParticles:
        """A record of particle arrays; ``lattice="auto"`` stores a regular lattice as one, a
        :class:`Lattice` replaces the positions, None always stores them scattered."""
        if isinstance(lattice, str):
            if lattice != "auto":
                raise ValueError(f"lattice must be 'auto', a Lattice or None, got {lattice!r}")
            lattice = find_lattice(positions)
        scattered = None if lattice is not None else positions
        return cls(momenta, a, sigma, mu, lattice, scattered, dict(metadata or {}))

    @classmethod
    def from_field(cls, jet_field, **keywords) -> JetzParticles:
        """A record of anything with JetField's attributes; keywords as in from_arrays."""
        f = jet_field
        return cls.from_arrays(*(f.positions, f.momenta, f.mu, f.sigma, f.a), **keywords)


class JetzWritten(NamedTuple):
    """File bytes, precision, and per stored array ("momenta", "mu", "sigma", "positions") the
    largest absolute difference between the values given and those a reader gets back; the
    float32 mantissa bits kept (23: all)."""

    nbytes: int
    precision: str
    errors: dict
    mantissa_bits: int = MANTISSA_BITS


def _finite(name: str, arr: np.ndarray) -> np.ndarray:
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or Inf")
    return arr


def find_lattice(positions, rtol: float = 1e-9) -> Lattice | None:
    """The lattice that ``positions`` are in 'ij' order, to ``rtol`` of their extent, or None."""
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2 or q.shape[1] not in (2, 3) or q.shape[0] < 2:
        return None
    lo, hi = q.min(axis=0), q.max(axis=0)
    tol = rtol * max(float(np.max(hi - lo)), float(np.abs(q).max()), 1e-300)
    shape = []
    for k in range(q.shape[1]):
        values = np.sort(q[:, k])
        shape.append(1 + int(np.count_nonzero(np.diff(values) > tol)))
    if math.prod(shape) != q.shape[0]:
        return None
    spacing = np.where(np.array(shape) > 1, (hi - lo) / np.maximum(np.array(shape) - 1, 1), 1.0)
    if np.any(spacing <= 0):
        return None
    lattice = Lattice(lo, spacing, tuple(shape))
    return lattice if np.allclose(lattice.positions(), q, rtol=0, atol=tol) else None


# --- writing -------------------------------------------------------------------------------


def _members(particles: JetzParticles, precision: str, position_bits: int, mantissa_bits=None):
    """Header fields, {array name: stored array}, {array name: added error}, scales."""
    p = particles
    arrays, errors, scales, fields = {}, {}, {}, {}
    arrays["momenta"], scales["momenta"], got = encode_float(p.momenta, precision, mantissa_bits)
    errors["momenta"] = float(np.abs(got - p.momenta).max(initial=0.0))
    fields["mu"] = None
    if p.mu is not None:
        n, d = p.count, p.dim
        flat = p.mu.reshape(n, d * d)
        trace = np.trace(p.mu, axis1=1, axis2=2)
        peak = max(float(np.abs(flat).max(initial=0.0)), 1e-300)
        trace_free = bool(np.all(np.abs(trace) <= 1e-9 * peak))
        kept = flat[:, :-1] if trace_free else flat
        arrays["mu"], scales["mu"], got = encode_float(kept, precision, mantissa_bits)
        errors["mu"] = float(np.abs(_full_mu(got, d, trace_free) - p.mu).max(initial=0.0))
        fields["mu"] = "trace-free" if trace_free else "full"
    if isinstance(p.sigma, float):
        fields["sigma"] = p.sigma
    else:
        fields["sigma"] = None
        arrays["sigma"], scales["sigma"], got = encode_float(p.sigma, precision, mantissa_bits)
        if np.any(got <= 0):
            raise ValueError(f"sigma down to {float(p.sigma.min()):.3g} rounds to 0 in {precision}")
        errors["sigma"] = float(np.abs(got - p.sigma).max(initial=0.0))
    fields["lattice"] = fields["positions"] = None
    if p.lattice is not None:
        lat = p.lattice
        keys = {"origin": lat.origin.tolist(), "spacing": lat.spacing.tolist()}
        fields["lattice"] = {**keys, "shape": list(lat.shape)}
    else:
        arrays["positions"], lo, step, got = quantise_positions(p.positions, position_bits)
        scales["positions"] = 1.0
        errors["positions"] = float(np.abs(got - p.positions).max(initial=0.0))
        fields["positions"] = {"bits": position_bits, "min": lo.tolist(), "step": step.tolist()}
    return fields, arrays, errors, scales


def _payloads(arrays: dict, filtered: bool) -> dict:
    """Each array's little-endian bytes; filtered, byte planes one after the other (the
    exponent bytes repeat, which deflate finds)."""
    planes = {name: arr.view(np.uint8).reshape(-1, arr.itemsize) for name, arr in arrays.items()}
    return {name: (b.T if filtered else b).tobytes() for name, b in planes.items()}


def _header(particles, fields, arrays, payloads, scales, errors, precision, filtered, metadata):
    entries = {
        name: {
            "member": f"{name}.bin",
            "dtype": arr.dtype.str,
            "shape": list(arr.shape),
            "scale": scales[name],
            "filter": "shuffle" if filtered else "none",
            "sha256": hashlib.sha256(payloads[name]).hexdigest(),
        }
        for name, arr in arrays.items()
    }
    return {
        "format": "jetz",
        "version": JETZ_VERSION,
        "minor": JETZ_MINOR,
        "dim": particles.dim,
        "count": particles.count,
        "order": particles.order,
        "a": particles.a,
        "layout": particles.layout,
        "precision": precision,
        **fields,
        "arrays": entries,
        "errors": errors,
        "metadata": metadata,
    }


def _json(header: dict) -> bytes:
    def plain(value):
        if isinstance(value, np.generic | np.ndarray):
            return value.tolist()
        raise TypeError(f"{type(value).__name__} is not JSON")

    try:
        text = json.dumps(header, sort_keys=True, separators=(",", ":"), default=plain)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"metadata is not JSON: {exc}") from None
    return text.encode("utf-8")


def _default_bits(precision: str, position_bits) -> int:
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    bits = (32 if precision == "float32" else 16) if position_bits is None else position_bits
    if bits not in POSITION_DTYPES:
        raise ValueError(f"position_bits must be 16 or 32, got {position_bits!r}")
    return bits


def write_jetz(
    target,
    particles: JetzParticles,
    *,
    precision="float32",
    compress=True,
    position_bits=None,
    mantissa_bits=None,
) -> JetzWritten:
    """Write ``particles`` as a .jetz file.

    Parameters
    ----------
    target : str, Path or binary file object
    particles : JetzParticles
    precision : {"float32", "float16"}
        Storage of momenta, mu and a per-particle sigma.  float32 keeps the float32 of every
        value; float16 adds at most 2^-11 of each array's largest magnitude.
    compress : bool
        Deflate every member (after a byte-plane shuffle); False stores them raw, the size
        :func:`jetz_size` predicts.
    position_bits : {16, 32}, optional
        Quantisation of scattered positions over their box; 32 with float32, 16 with float16.
    mantissa_bits : int, optional
        float32 only: round momenta, mu and sigma to this many mantissa bits
        (``MIN_MANTISSA_BITS`` to 23; ``round_mantissa``), so that deflate stores them in
        fewer bytes.  The header's ``mantissaBits`` says so; readers need nothing else.

    Returns
    -------
    JetzWritten
        The file's bytes and the largest error each stored array added.
    """
    bits = _default_bits(precision, position_bits)
    if mantissa_bits is not None:
        if precision != "float32":
            raise ValueError(f"mantissa_bits needs float32, got precision {precision!r}")
        if not MIN_MANTISSA_BITS <= int(mantissa_bits) <= MANTISSA_BITS:
            raise ValueError(
                f"mantissa_bits must be in [{MIN_MANTISSA_BITS}, {MANTISSA_BITS}], "
                f"got {mantissa_bits!r}"
            )
        mantissa_bits = int(mantissa_bits)
    fields, arrays, errors, scales = _members(particles, precision, bits, mantissa_bits)
    payloads = _payloads(arrays, compress)
    header = _header(
        particles, fields, arrays, payloads, scales, errors, precision, compress, particles.metadata
    )
    if mantissa_bits is not None and mantissa_bits < MANTISSA_BITS:
        header["mantissaBits"] = mantissa_bits
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        zf.writestr(zipfile.ZipInfo(HEADER, _DATE), _json(header), compress_type=method)
        for name, payload in payloads.items():
            zf.writestr(zipfile.ZipInfo(f"{name}.bin", _DATE), payload, compress_type=method)
    data = buffer.getvalue()
    Path(target).write_bytes(data) if isinstance(target, str | Path) else target.write(data)
    return JetzWritten(len(data), precision, errors, mantissa_bits or MANTISSA_BITS)


def jetz_size(
    count: int,
    dim: int,
    order: int,
    layout: str,
    precision: str = "float32",
    *,
    per_particle_sigma: bool = False,
    position_bits=None,
    trace_free: bool = True,
    metadata=None,
) -> int:
    """Predicted bytes of an uncompressed .jetz file (``compress=False``) of ``count`` particles.

    The arrays and the zip structure are counted exactly, the header with its numbers at a
    typical length: the prediction is within a few tens of bytes of the file.  A compressed
    file is smaller (but for a few bytes of deflate framing on incompressible members).
    """
    if layout not in ("lattice", "scattered") or order not in (0, 1) or dim not in (2, 3):
        raise ValueError(f"no .jetz layout {layout!r} of order {order} in {dim}D")
    bits = _default_bits(precision, position_bits)
    n, f = int(count), np.dtype(FLOAT_DTYPES[precision])
    shapes = {"momenta": ((n, dim), f)}
    if order == 1:
        shapes["mu"] = ((n, dim * dim - (1 if trace_free else 0)), f)
    if per_particle_sigma:
        shapes["sigma"] = ((n,), f)
    if layout == "scattered":
        shapes["positions"] = ((n, dim), np.dtype(POSITION_DTYPES[bits]))
    x = _TYPICAL_FLOAT
    fields = {"mu": None if order == 0 else ("trace-free" if trace_free else "full")}
    fields.update(sigma=None if per_particle_sigma else x, lattice=None, positions=None)
    if layout == "lattice":
        side = max(2, round(n ** (1 / dim)))
        fields["lattice"] = {"origin": [x] * dim, "spacing": [x] * dim, "shape": [side] * dim}
    else:
        fields["positions"] = {"bits": bits, "min": [x] * dim, "step": [x] * dim}
    arrays = {name: np.empty(0, dtype) for name, (_, dtype) in shapes.items()}
    # float32 arrays are not scaled; float16 ones by a power of two such as this
    scales = {name: 1.0 if precision == "float32" else 0.0078125 for name in shapes}
    particles = SimpleNamespace(dim=dim, count=n, order=order, a=1.0, layout=layout)
    payloads, errors = {name: b"" for name in shapes}, {name: _TYPICAL_ERROR for name in shapes}
    scales["positions"] = 1.0
    header = _header(particles, fields, arrays, payloads, scales, errors, precision, False, {})
    header["metadata"] = metadata or {}
    for name, (shape, _) in shapes.items():
        header["arrays"][name]["shape"] = list(shape)
    data = sum(math.prod(shape) * dtype.itemsize for shape, dtype in shapes.values())
    names = [HEADER] + [f"{name}.bin" for name in shapes]
    structure = sum(_ZIP_MEMBER + 2 * len(name.encode()) for name in names) + _ZIP_END
    return data + structure + len(_json(header))


# --- reading -------------------------------------------------------------------------------


def read_jetz(source) -> JetzParticles:
    """Read a .jetz file: a path, bytes or a binary file object.

    Raises
    ------
    ValueError
        Naming the cause: not a zip or truncated, a missing header or member, another format,
        a newer version, a shape or dtype that disagrees with the header, a corrupted member,
        NaN or Inf, a sigma <= 0.
    """
    if isinstance(source, str | Path):
        data = Path(source).read_bytes()
    elif isinstance(source, bytes | bytearray | memoryview):
        data = bytes(source)
    else:
        data = source.read()
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, EOFError, OSError, ValueError):
        if data[:4] == b"PK\x03\x04":
            raise ValueError("the .jetz file is truncated or damaged: no zip directory") from None
        raise ValueError("not a .jetz file: not a zip archive") from None
    with zf:
        header = _read_header(zf)
        arrays = {name: _read_array(zf, name, entry) for name, entry in header["arrays"].items()}
    try:
        return _record(header, arrays)
    except (KeyError, TypeError, IndexError) as exc:
        raise ValueError(f"header.json is inconsistent: {exc!r}") from None


def _member(zf: zipfile.ZipFile, name: str, size_limit: int | None = None) -> bytes:
    try:
        info = zf.getinfo(name)
    except KeyError:
        raise ValueError(f"{name} is missing") from None
    if size_limit is not None and info.file_size > size_limit:
        raise ValueError(f"{name} has {info.file_size} bytes, more than the {size_limit} expected")
    try:
        return zf.read(info)
    except NotImplementedError:
        raise ValueError(f"{name} uses a compression this reader does not support") from None
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError):
        raise ValueError(f"{name} is corrupted") from None


def _read_header(zf: zipfile.ZipFile) -> dict:
    raw = _member(zf, HEADER, _MAX_HEADER)
    try:
        header = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise ValueError("header.json is not valid JSON") from None
    if not isinstance(header, dict) or header.get("format") != "jetz":
        found = header.get("format") if isinstance(header, dict) else None
        raise ValueError(f"not a .jetz file: header.json says format {found!r}")
    version = header.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ValueError(f"header.json has no valid version: {version!r}")
    if version > JETZ_VERSION:
        raise ValueError(
            f"written by a newer Jetfield: version {version}, this one reads {JETZ_VERSION}"
        )
    for key, kind in (("dim", int), ("count", int), ("order", int), ("arrays", dict)):
        if not isinstance(header.get(key), kind):
            raise ValueError(f"header.json: {key!r} is missing or not {kind.__name__}")
    d, order, n = header["dim"], header["order"], header["count"]
    if d not in (2, 3) or order not in (0, 1) or n < 0:
        raise ValueError(f"header.json: dim {d}, order {order}, count {n} is no particle set")
    if header.get("layout") not in ("lattice", "scattered"):
        raise ValueError(f"header.json: unknown layout {header.get('layout')!r}")
    return header


def _read_array(zf: zipfile.ZipFile, name: str, entry) -> np.ndarray:
    if not isinstance(entry, dict):
        raise ValueError(f"header.json: the entry of array {name!r} is not an object")
    member = entry.get("member", f"{name}.bin")
    dtype, shape = entry.get("dtype"), entry.get("shape")
    if dtype not in _ALLOWED_DTYPES:
        raise ValueError(f"{member}: dtype {dtype!r} is not one of {sorted(_ALLOWED_DTYPES)}")
    if not (isinstance(shape, list) and all(isinstance(s, int) and s >= 0 for s in shape)):
        raise ValueError(f"{member}: shape {shape!r} is not a list of counts")
    itemsize = np.dtype(dtype).itemsize
    expected = math.prod(shape) * itemsize
    raw = _member(zf, member, expected)
    if len(raw) != expected:
        raise ValueError(f"{member} has {len(raw)} bytes, its shape {shape} needs {expected}")
    if hashlib.sha256(raw).hexdigest() != entry.get("sha256"):
        raise ValueError(f"{member} is corrupted (its sha256 differs from the header's)")
    if entry.get("filter", "none") not in ("none", "shuffle"):
        raise ValueError(f"{member}: unknown filter {entry.get('filter')!r}")
    if entry.get("filter") == "shuffle":  # byte planes back to values
        raw = np.frombuffer(raw, np.uint8).reshape(itemsize, -1).T.tobytes()
    scale = entry.get("scale", 1.0)
    if not isinstance(scale, int | float) or not math.isfinite(scale) or scale <= 0:
        raise ValueError(f"{member}: scale {scale!r} is not a positive number")
    values = np.frombuffer(raw, dtype=dtype).reshape(shape).astype(float)
    return values if dtype in ("<u2", "<u4") else _finite(name, values * scale)


def _expect(name: str, arrays: dict, shape: tuple) -> np.ndarray:
    if name not in arrays:
        raise ValueError(f"header.json lists no {name} array")
    if arrays[name].shape != shape:
        raise ValueError(f"{name} has shape {list(arrays[name].shape)}, expected {list(shape)}")
    return arrays[name]


def _full_mu(kept: np.ndarray, d: int, trace_free: bool) -> np.ndarray:
    n = kept.shape[0]
    if not trace_free:
        return kept.reshape(n, d, d)
    last = -kept[:, [k * (d + 1) for k in range(d - 1)]].sum(axis=1)
    return np.concatenate([kept, last[:, None]], axis=1).reshape(n, d, d)


def _record(header: dict, arrays: dict) -> JetzParticles:
    n, d = header["count"], header["dim"]
    momenta = _expect("momenta", arrays, (n, d))
    mu = None
    if header["order"] == 1:
        layout = header.get("mu")
        if layout not in ("trace-free", "full"):
            raise ValueError(f"header.json: unknown mu layout {layout!r}")
        kept = d * d - 1 if layout == "trace-free" else d * d
        mu = _full_mu(_expect("mu", arrays, (n, kept)), d, layout == "trace-free")
    sigma = header.get("sigma")
    if sigma is None:
        sigma = _expect("sigma", arrays, (n,))
    elif not isinstance(sigma, int | float) or not math.isfinite(sigma):
        raise ValueError(f"header.json: sigma {sigma!r} is not a number")
    lattice = positions = None
    if header["layout"] == "lattice":
        spec = header.get("lattice")
        if not isinstance(spec, dict):
            raise ValueError("header.json: the lattice layout has no lattice")
        lattice = Lattice(spec["origin"], spec["spacing"], spec["shape"])
    else:
        spec = header.get("positions")
        if not isinstance(spec, dict):
            raise ValueError("header.json: the scattered layout has no positions")
        k = _expect("positions", arrays, (n, d))
        lo, step = np.asarray(spec["min"], dtype=float), np.asarray(spec["step"], dtype=float)
        if lo.shape != (d,) or step.shape != (d,):
            raise ValueError(f"header.json: positions min and step need {d} entries each")
        positions = _finite("positions", lo + k * step)
    metadata = header.get("metadata", {})
    metadata = metadata if isinstance(metadata, dict) else {}
    return JetzParticles(momenta, header.get("a", 1.0), sigma, mu, lattice, positions, metadata)
