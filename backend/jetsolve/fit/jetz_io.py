"""Fitted particles as a .jetz file and back: the record, the stored field, the scene.

A fit's particles go to ``formats.jetz`` as a lattice when they are one (the grid layout and
every ratio fit: implicit positions), else scattered.  What a user gets is the field of the
particles read back (float16 rounds the momenta), so reports are measured on that field;
``stored_field`` rebuilds it.  ``scene_from_jetz`` makes the scene document of free
particles that every scene consumer (``jetsolve sample``, the server's exports, the editor)
reads.
"""

from __future__ import annotations

import io
from typing import NamedTuple

import numpy as np

from jetsolve.field.jet_field import JetField
from jetsolve.formats.jetz import JetzParticles, JetzWritten, read_jetz, write_jetz
from jetsolve.formats.jetz_numbers import MANTISSA_BITS, MIN_MANTISSA_BITS

__all__ = [
    "JETZ_MEDIA_TYPE",
    "StoredFit",
    "scene_from_jetz",
    "store_fit",
    "stored_field",
]

JETZ_MEDIA_TYPE = "application/vnd.jetfield.jetz+zip"
#: Bounds of a scene made from a file without them: the particles' box grown by this many
#: sigmas.
_PAD_SIGMAS = 3.0


class StoredFit(NamedTuple):
    """The .jetz bytes of a fit, what writing them reported, and the field read back."""

    data: bytes
    written: JetzWritten
    particles: JetzParticles
    field: JetField


def stored_field(particles: JetzParticles, tol: float | None = None) -> JetField:
    """The JetField of a .jetz record."""
    arrays = particles.field_arrays()._asdict()
    return JetField(**arrays) if tol is None else JetField(**arrays, tol=tol)


def store_fit(
    field: JetField,
    *,
    metadata=None,
    precision: str = "float32",
    compress: bool = True,
    mantissa_bits=None,
    max_bytes=None,
) -> StoredFit:
    """The .jetz file of ``field`` (lattice when the positions are one) and its read-back.

    With ``max_bytes`` (float32, deflated), the most mantissa bits whose file is within it
    (``formats.jetz_numbers.round_mantissa``: from 23 down to ``MIN_MANTISSA_BITS``, the smallest
    file when none is); a file within it at full precision is not rounded.
    """
    if max_bytes is not None and precision == "float32" and compress:
        return _store_within(field, metadata, int(max_bytes))
    mu = field.mu if field.mu is not None and np.any(field.mu) else None
    record = JetzParticles.from_arrays(
        field.positions, field.momenta, mu, field.sigma, field.a, metadata=metadata or {}
    )
    buffer = io.BytesIO()
    written = write_jetz(
        buffer, record, precision=precision, compress=compress, mantissa_bits=mantissa_bits
    )
    data = buffer.getvalue()
    back = read_jetz(data)
    return StoredFit(data, written, back, stored_field(back))


def _store_within(field: JetField, metadata, max_bytes: int) -> StoredFit:
    """Bisection on the mantissa bits (the file shrinks with each bit dropped)."""
    full = store_fit(field, metadata=metadata)
    if len(full.data) <= max_bytes:
        return full
    tried = {}
    lo, hi = MIN_MANTISSA_BITS, MANTISSA_BITS - 1
    while lo <= hi:
        bits = (lo + hi) // 2
        tried[bits] = store_fit(field, metadata=metadata, mantissa_bits=bits)
        lo, hi = (bits + 1, hi) if len(tried[bits].data) <= max_bytes else (lo, bits - 1)
    # hi: the most bits that fit, or below the range when none does: then the bisection
    # ended on MIN_MANTISSA_BITS, the smallest file
    return tried.get(hi) or tried[MIN_MANTISSA_BITS]


def scene_from_jetz(particles: JetzParticles, source: str = "") -> dict:
    """A scene document of the file's particles, all free, with momenta (and mu).

    The bounds are the file's ``metadata.bounds`` (a fit stores its box) or the particles'
    box grown by three sigmas.
    """
    f = particles.field_arrays()
    d = particles.dim
    bounds = particles.metadata.get("bounds") if isinstance(particles.metadata, dict) else None
    try:
        lo = np.asarray(bounds["min"], float).reshape(d)
        hi = np.asarray(bounds["max"], float).reshape(d)
        if not np.all(hi > lo):
            raise ValueError
    except (TypeError, KeyError, ValueError):
        pad = _PAD_SIGMAS * float(np.max(f.sigma, initial=0.0))
        lo = f.positions.min(axis=0) - pad if particles.count else -np.ones(d)
        hi = f.positions.max(axis=0) + pad if particles.count else np.ones(d)
    out = []
    for b in range(particles.count):
        p = {
            "position": f.positions[b].tolist(),
            "sigma": float(f.sigma[b]),
            "momentum": f.momenta[b].tolist(),
        }
        if f.mu is not None and np.any(f.mu[b]):
            p.update(order=1, mu=f.mu[b].tolist())
        else:
            p["order"] = 0
        out.append(p)
    meta = {"jetz": {"particles": particles.count, "layout": particles.layout}}
    if source:
        meta["jetz"]["source"] = source
    return {
        "schemaVersion": 1,
        "dim": d,
        "kernel": {"a": f.a},
        "bounds": {"min": lo.tolist(), "max": hi.tolist()},
        "particles": out,
        "elements": [],
        "meta": meta,
    }
