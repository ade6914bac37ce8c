"""Imported velocity fields: read an uploaded file, keep its samples, preview its slices.

An upload is read into cell-centred samples (:func:`parse_field`), kept in the field cache
(:mod:`app.field_cache`) and answered with its preview: grid, box, speeds, finite-difference
divergence, the middle slice (speed and divergence images, streamlines). Other slices are
previewed from the cache; ``app.services.projections`` fits a cached field.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from app.core.errors import Invalid, TooLarge
from app.field_cache import CachedField, FieldCache
from app.models.fields import (
    DivergencePublic,
    FieldPublic,
    ScalarImagePublic,
    SliceLinePublic,
    SlicePublic,
)
from jetsolve import (
    FORMATS,
    SLICE_AXES,
    FieldSlice,
    FieldSummary,
    GridField,
    ScalarImage,
    cell_grid_field,
    field_slice,
    read_field,
    summarize,
    vdb_status,
)

#: Largest field file accepted (bytes).
MAX_UPLOAD_BYTES = 256 * 1024 * 1024
#: Most samples of an imported grid (a 160^3 or 2048^2 grid).
MAX_VOXELS = 4_194_304
#: Relative divergence (max |div u| h / max |u|) above which the preview warns that the fit
#: will change the field visibly.
STRONG_DIVERGENCE = 0.05

ZIP_MAGIC = b"PK"


def check_upload_size(body: bytes) -> None:
    """:class:`TooLarge` when the file is over ``MAX_UPLOAD_BYTES``."""
    if len(body) > MAX_UPLOAD_BYTES:
        raise TooLarge(f"field file is {len(body):,} bytes; the limit is {MAX_UPLOAD_BYTES:,}")


class ParsedField(NamedTuple):
    """Cell-centred samples of an upload, and what the file left unsaid (VF: no bounds)."""

    data: GridField
    notes: list[str]


def _read(body: bytes, format: str):
    """The file read by jetsolve; ValueError naming the cause, never the temporary path."""
    with tempfile.TemporaryDirectory(prefix="jetfield-import-") as tmp:
        path = Path(tmp) / f"upload.{format}"
        path.write_bytes(body)
        label = FORMATS[format].label
        try:
            if format == "npz" and not body.startswith(ZIP_MAGIC):
                raise ValueError("not an NPZ file (a zip archive starts with 'PK')")
            # NPZ and VTI check the sample count before they inflate anything
            limits = {"max_samples": MAX_VOXELS} if format in ("npz", "vti") else {}
            return read_field(path, format=format, **limits)
        except Exception as exc:  # any reader failure is a bad file, said with its reason
            reason = (
                str(exc).replace(f"{path}: ", "").replace(str(path), "the file")
                or type(exc).__name__
            )
            raise ValueError(f"cannot read the body as {format} ({label}): {reason}") from None


def parse_field(body: bytes, format: str) -> ParsedField:
    """Read the bytes as ``format`` into cell-centred samples; ValueError naming the cause."""
    if format == "vdb":
        vdb = vdb_status()
        if not vdb.available:
            raise ValueError(f"VDB files cannot be read on this server: {vdb.reason}")
    imported = _read(body, format)
    shape = " x ".join(map(str, imported.resolution))
    voxels = int(np.prod(imported.resolution))
    if voxels > MAX_VOXELS:
        raise ValueError(f"the grid {shape} has {voxels:,} samples; the limit is {MAX_VOXELS:,}")
    thin = [SLICE_AXES[k] for k, n in enumerate(imported.resolution) if n < 2]
    if thin:
        raise ValueError(
            f"axis {', '.join(thin)} has 1 sample ({shape}): at least 2 per axis are needed "
            "for finite differences and a fit (a 2D field exported as one Z slice: "
            "import its NPZ or VTI instead)"
        )
    notes = []
    if imported.metadata.get("bounds_from_file") is False:
        notes.append(
            f"{format} files store no bounds: the box is taken as [-N/2, N/2] voxels per axis"
        )
    return ParsedField(cell_grid_field(imported), notes)


def image_public(image: ScalarImage) -> ScalarImagePublic:
    """An 8-bit image of one scalar on a slice."""
    return ScalarImagePublic(
        width=image.width,
        height=image.height,
        min=image.vmin,
        max=image.vmax,
        symmetric=image.symmetric,
        levels=image.levels().tolist(),
    )


def _slice_public(s: FieldSlice) -> SlicePublic:
    return SlicePublic(
        axis=SLICE_AXES[s.axis],
        index=s.index,
        count=s.count,
        coordinate=s.coordinate,
        u_axis=SLICE_AXES[s.u_axis],
        v_axis=SLICE_AXES[s.v_axis],
        u_range=list(s.u_range),
        v_range=list(s.v_range),
        speed=image_public(s.speed),
        divergence=image_public(s.divergence),
        streamlines=[SliceLinePublic(points=np.round(line, 5).tolist()) for line in s.lines],
    )


def _warnings(s: FieldSummary) -> list[str]:
    if s.max_speed == 0:
        return ["the field is zero everywhere: there is nothing to fit"]
    if s.div_relative > STRONG_DIVERGENCE:
        return [
            "the field is far from divergence-free "
            f"(max |div u| h / max |u| = {s.div_relative:.3g}): "
            "the particles keep only its divergence-free part, so expect a larger error"
        ]
    return []


def _field_public(
    entry: CachedField, first_slice: FieldSlice, ttl: float, notes: list[str]
) -> FieldPublic:
    s = entry.summary
    return FieldPublic(
        id=entry.id,
        format=entry.format,
        name=entry.name,
        dim=s.dim,
        resolution=list(s.resolution),
        bounds_min=list(s.bounds_min),
        bounds_max=list(s.bounds_max),
        spacing=list(s.spacing),
        max_speed=s.max_speed,
        mean_speed=s.mean_speed,
        divergence=DivergencePublic(fd_max=s.div_max, fd_mean=s.div_mean, relative=s.div_relative),
        bytes=entry.nbytes,
        expires_in_seconds=ttl,
        slice=_slice_public(first_slice),
        warnings=[*notes, *_warnings(s)],
    )


def _slice(data: GridField, axis: str | None, index: int | None) -> FieldSlice:
    try:
        return field_slice(data, None if axis is None else SLICE_AXES.index(axis), index)
    except ValueError as exc:
        raise Invalid(
            str(exc), path="/index" if str(exc).startswith("index") else "/axis"
        ) from None


def import_field(
    cache: FieldCache,
    body: bytes,
    format: str,
    name: str = "",
    axis: str | None = None,
    index: int | None = None,
) -> FieldPublic:
    """Read an uploaded field file, keep its samples and preview the slice at ``axis``/``index``.

    Raises :class:`TooLarge` (the file, or its samples for the cache) or :class:`Invalid` (an
    empty or unreadable file, a bad slice).
    """
    check_upload_size(body)
    if not body:
        raise Invalid("the request body must be the field file; it is empty")
    try:
        data, notes = parse_field(body, format)
    except ValueError as exc:
        raise Invalid(str(exc)) from None
    preview = _slice(data, axis, index)
    entry = cache.put(data, summarize(data), format, name)
    return _field_public(entry, preview, cache.ttl_seconds, notes)


def slice_of(cache: FieldCache, field_id: str, axis: str | None, index: int | None) -> SlicePublic:
    """Another slice of a cached field; ``FieldNotFound`` when it is gone."""
    entry = cache.get(field_id)
    return _slice_public(_slice(entry.load(), axis, index))


def forget(cache: FieldCache, field_id: str) -> None:
    """Drop a cached field; ``FieldNotFound`` when it is gone already."""
    cache.delete(field_id)
