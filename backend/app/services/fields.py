"""Imported velocity fields: read an uploaded file, keep its samples, preview its slices.

An upload is read into cell-centred samples (:func:`parse_field`), with a frame's scalars
(density, temperature: NPZ, VTI, VDB), kept in the field cache (:mod:`app.field_cache`) and
answered with its preview: grid, box, speeds, finite-difference divergence, the middle slice
(speed and divergence images, streamlines). Other slices are previewed from the cache;
``app.services.projections`` fits a cached field, ``app.services.deformations`` deforms it.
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
    ScalarPublic,
    SliceLinePublic,
    SlicePublic,
)
from jetsolve import (
    FORMATS,
    SLICE_AXES,
    FieldSlice,
    FieldSummary,
    Frame,
    GridField,
    ImportedField,
    ScalarImage,
    cell_grid_field,
    field_slice,
    read_field,
    read_frame,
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


#: Formats whose files may hold a frame's scalars besides (or instead of) the velocity.
FRAME_UPLOADS = ("npz", "vti", "vdb")


class ParsedField(NamedTuple):
    """Cell-centred samples of an upload, and what the file left unsaid (VF: no bounds).

    ``scalars`` are a frame's (NPZ, VTI, VDB) on the same grid; ``has_velocity`` is False
    for a frame of scalars alone, whose ``data`` is then a zero velocity on their grid.
    """

    data: GridField
    notes: list[str]
    scalars: dict = {}
    has_velocity: bool = True


def _reason(exc: Exception, path: Path) -> str:
    return str(exc).replace(f"{path}: ", "").replace(str(path), "the file") or type(exc).__name__


def _read(body: bytes, format: str):
    """The velocity (or None) and the frame (or the frame reader's failure) of the file read by
    jetsolve; ValueError naming the cause, never the temporary path."""
    with tempfile.TemporaryDirectory(prefix="jetfield-import-") as tmp:
        path = Path(tmp) / f"upload.{format}"
        path.write_bytes(body)
        label = FORMATS[format].label
        if format == "npz" and not body.startswith(ZIP_MAGIC):
            raise ValueError(
                f"cannot read the body as {format} ({label}): not an NPZ file (a zip archive "
                "starts with 'PK')"
            )
        frame: Frame | str | None = None
        if format in FRAME_UPLOADS:
            try:
                frame = read_frame(path, max_samples=MAX_VOXELS)
            except Exception as exc:  # a file that is no frame may still be a velocity
                frame = _reason(exc, path)
        try:
            # NPZ and VTI check the sample count before they inflate anything
            limits = {"max_samples": MAX_VOXELS} if format in ("npz", "vti") else {}
            return read_field(path, format=format, **limits), frame
        except Exception as exc:  # any reader failure is a bad file, said with its reason
            if isinstance(frame, Frame) and frame.velocity is None:
                return None, frame  # scalars alone
            raise ValueError(
                f"cannot read the body as {format} ({label}): {_reason(exc, path)}"
            ) from None


def _scalars_of(frame, imported, format: str, notes: list[str]) -> dict:
    """The frame's scalars when they share the velocity's grid; a bad scalar is refused."""
    if isinstance(frame, str):
        if "NaN" in frame or "one grid" in frame or "limit" in frame:
            raise ValueError(f"cannot read the body as {format}: {frame}")
        return {}
    if frame is None or not frame.scalars:
        return {}
    same = tuple(frame.resolution) == tuple(imported.resolution) and np.allclose(
        frame.bounds_min, imported.bounds_min
    )
    if not same:
        notes.append("the file's scalars are not on the velocity's cells: they were not kept")
        return {}
    return {name: np.asarray(v, dtype=np.float32) for name, v in frame.scalars.items()}


def parse_field(body: bytes, format: str, *, scalars_alone: bool = False) -> ParsedField:
    """Read the bytes as ``format`` into cell-centred samples; ValueError naming the cause.

    A frame of scalars alone (no velocity) is refused unless ``scalars_alone`` (imports keep
    it for deformations; a projection needs a velocity).
    """
    if format == "vdb":
        vdb = vdb_status()
        if not vdb.available:
            raise ValueError(f"VDB files cannot be read on this server: {vdb.reason}")
    imported, frame = _read(body, format)
    has_velocity = imported is not None
    if not has_velocity and not scalars_alone:
        raise ValueError(
            f"the {format} file holds scalars ({', '.join(frame.scalars)}) but no velocity: "
            "there is nothing to fit"
        )
    if not has_velocity:
        zeros = np.zeros((*frame.resolution, frame.dim))
        imported = ImportedField(zeros, frame.bounds_min, frame.bounds_max, "cell", {})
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
    if not has_velocity:
        notes.append(
            "the file holds no velocity, only scalars: the preview is of a zero velocity and "
            "the field can be deformed, not projected"
        )
        scalars = {k: np.asarray(v, dtype=np.float32) for k, v in frame.scalars.items()}
    else:
        scalars = _scalars_of(frame, imported, format, notes)
    return ParsedField(cell_grid_field(imported), notes, scalars, has_velocity)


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
    scalars = [ScalarPublic(name=n, min=lo, max=hi) for n, lo, hi in entry.scalars]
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
        warnings=[*notes, *(_warnings(s) if entry.has_velocity else [])],
        scalars=scalars,
        has_velocity=entry.has_velocity,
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
        data, notes, scalars, has_velocity = parse_field(body, format, scalars_alone=True)
    except ValueError as exc:
        raise Invalid(str(exc)) from None
    preview = _slice(data, axis, index)
    entry = cache.put(
        data, summarize(data), format, name, scalars=scalars, has_velocity=has_velocity
    )
    return _field_public(entry, preview, cache.ttl_seconds, notes)


def slice_of(cache: FieldCache, field_id: str, axis: str | None, index: int | None) -> SlicePublic:
    """Another slice of a cached field; ``FieldNotFound`` when it is gone."""
    entry = cache.get(field_id)
    return _slice_public(_slice(entry.load_preview(), axis, index))


def forget(cache: FieldCache, field_id: str) -> None:
    """Drop a cached field; ``FieldNotFound`` when it is gone already."""
    cache.delete(field_id)
