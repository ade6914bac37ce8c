"""``/api/fields``: import a velocity field file and preview it before projecting it.

``POST /api/fields?format=npz`` takes the file as the raw body, reads it, keeps
its samples for a while (see :mod:`app.field_store`) and answers with the
preview: grid, box, speeds, finite-difference divergence, the middle slice
(speed and divergence images, streamlines).  ``GET /api/fields/{id}/slice``
gives another slice; ``POST /api/projections?field={id}`` fits it.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
from fastapi import APIRouter, Query, Request, Response, status
from fastapi.concurrency import run_in_threadpool

from app.errors import ApiError
from app.field_store import FieldNotFound, FieldStoreDep, FieldTooLarge, StoredField
from app.models.errors import ErrorPublic
from app.models.fields import (
    DivergencePublic,
    FieldPublic,
    ScalarImagePublic,
    SliceLinePublic,
    SlicePublic,
)
from jetsolve.field.grid_field import GridField
from jetsolve.fit.field_summary import (
    AXES,
    FieldSlice,
    ScalarImage,
    cell_grid_field,
    field_slice,
    summarize,
)
from jetsolve.formats import FORMATS, read_field, vdb_status

router = APIRouter(prefix="/fields", tags=["fields"])

FieldFormat = Literal["npz", "vti", "vdb", "fga", "vf"]
#: Largest field file accepted (bytes).
MAX_UPLOAD_BYTES = 256 * 1024 * 1024
#: Most samples of an imported grid (a 160^3 or 2048^2 grid).
MAX_VOXELS = 4_194_304

ZIP_MAGIC = b"PK"

ERRORS = {code: {"model": ErrorPublic} for code in (404, 413, 422)}


def _refuse(
    message: str, path: str = "", code: int = status.HTTP_422_UNPROCESSABLE_ENTITY
) -> ApiError:
    return ApiError(code, path, message)


async def read_body(request: Request) -> bytes:
    """The raw body: 413 over the limit, 422 when empty."""
    body = await request.body()
    if len(body) > MAX_UPLOAD_BYTES:
        raise _refuse(
            f"field file is {len(body):,} bytes; the limit is {MAX_UPLOAD_BYTES:,}",
            code=status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
        )
    if not body:
        raise _refuse("the request body must be the field file; it is empty")
    return body


class ParsedField(NamedTuple):
    """Cell-centred samples of an upload, and what the file left unsaid (VF: no bounds)."""

    data: GridField
    notes: list[str]


def parse_field(body: bytes, format: str) -> ParsedField:
    """Read the bytes as ``format`` into cell-centred samples; ValueError naming the cause.

    The messages never show the temporary file's path.
    """
    if format == "vdb":
        vdb = vdb_status()
        if not vdb.available:
            raise ValueError(f"VDB files cannot be read on this server: {vdb.reason}")
    with tempfile.TemporaryDirectory(prefix="jetfield-import-") as tmp:
        path = Path(tmp) / f"upload.{format}"
        path.write_bytes(body)
        label = FORMATS[format].label
        try:
            if format == "npz" and not body.startswith(ZIP_MAGIC):
                raise ValueError("not an NPZ file (a zip archive starts with 'PK')")
            imported = read_field(path, format=format)
        except Exception as exc:  # noqa: BLE001 - any reader failure is a bad file, said with the reader's reason
            reason = (
                str(exc).replace(f"{path}: ", "").replace(str(path), "the file")
                or type(exc).__name__
            )
            raise ValueError(f"cannot read the body as {format} ({label}): {reason}") from None
    voxels = int(np.prod(imported.resolution))
    if voxels > MAX_VOXELS:
        raise ValueError(
            f"the grid {' x '.join(map(str, imported.resolution))} has {voxels:,} samples; the limit is {MAX_VOXELS:,}"
        )
    thin = [AXES[k] for k, n in enumerate(imported.resolution) if n < 2]
    if thin:
        raise ValueError(
            f"axis {', '.join(thin)} has 1 sample ({' x '.join(map(str, imported.resolution))}): at least 2 per axis are needed "
            "for finite differences and a fit (a 2D field exported as one Z slice: import its NPZ or VTI instead)"
        )
    notes = []
    if imported.metadata.get("bounds_from_file") is False:
        notes.append(
            f"{format} files store no bounds: the box is taken as [-N/2, N/2] voxels per axis"
        )
    return ParsedField(cell_grid_field(imported), notes)


def image_public(image: ScalarImage) -> ScalarImagePublic:
    return ScalarImagePublic(
        width=image.width,
        height=image.height,
        min=image.vmin,
        max=image.vmax,
        symmetric=image.symmetric,
        levels=image.levels().tolist(),
    )


def slice_public(s: FieldSlice) -> SlicePublic:
    return SlicePublic(
        axis=AXES[s.axis],
        index=s.index,
        count=s.count,
        coordinate=s.coordinate,
        u_axis=AXES[s.u_axis],
        v_axis=AXES[s.v_axis],
        u_range=list(s.u_range),
        v_range=list(s.v_range),
        speed=image_public(s.speed),
        divergence=image_public(s.divergence),
        streamlines=[SliceLinePublic(points=np.round(line, 5).tolist()) for line in s.lines],
    )


def field_public(
    entry: StoredField, first_slice: FieldSlice, ttl: float, notes: list[str]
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
        slice=slice_public(first_slice),
        warnings=[*notes, *field_warnings(s)],
    )


#: Relative divergence (max |div u| h / max |u|) above which the preview says the fit will change the field visibly.
STRONG_DIVERGENCE = 0.05


def field_warnings(s) -> list[str]:
    if s.max_speed == 0:
        return ["the field is zero everywhere: there is nothing to fit"]
    if s.div_relative > STRONG_DIVERGENCE:
        return [
            f"the field is far from divergence-free (max |div u| h / max |u| = {s.div_relative:.3g}): "
            "the particles keep only its divergence-free part, so expect a larger error"
        ]
    return []


def _slice_or_422(data: GridField, axis: str | None, index: int | None) -> FieldSlice:
    try:
        return field_slice(data, None if axis is None else AXES.index(axis), index)
    except ValueError as exc:
        raise _refuse(str(exc), "/index" if str(exc).startswith("index") else "/axis") from None


def stored_field(store, field_id: str) -> StoredField:
    """The stored field, or 404 naming the id."""
    try:
        return store.get(field_id)
    except FieldNotFound:
        raise _refuse(
            f"no field {field_id!r} (unknown, or expired: import it again)",
            "/id",
            status.HTTP_404_NOT_FOUND,
        ) from None


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=FieldPublic,
    responses=ERRORS,
    summary="Import a field file (raw body) and preview it",
)
async def create_field(
    request: Request,
    store: FieldStoreDep,
    format: FieldFormat = Query(description="format of the uploaded file"),
    name: str = Query(default="", max_length=200, description="the file's name, shown back"),
    axis: Literal["x", "y", "z"] | None = Query(
        default=None, description="slice axis of the preview (3D; default z)"
    ),
    index: int | None = Query(default=None, ge=0, description="slice index (default the middle)"),
) -> FieldPublic:
    body = await read_body(request)

    def work() -> FieldPublic:
        try:
            data, notes = parse_field(body, format)
        except ValueError as exc:
            raise _refuse(str(exc)) from None
        preview = _slice_or_422(data, axis, index)
        try:
            entry = store.put(data, summarize(data), format, name)
        except FieldTooLarge as exc:
            raise _refuse(str(exc), code=status.HTTP_413_REQUEST_ENTITY_TOO_LARGE) from None
        return field_public(entry, preview, store.ttl_seconds, notes)

    return await run_in_threadpool(work)


@router.get(
    "/{field_id}/slice",
    response_model=SlicePublic,
    responses=ERRORS,
    summary="Another slice of an imported field",
)
async def get_slice(
    field_id: str,
    store: FieldStoreDep,
    axis: Literal["x", "y", "z"] | None = None,
    index: int | None = Query(default=None, ge=0),
) -> SlicePublic:
    entry = stored_field(store, field_id)
    return await run_in_threadpool(lambda: slice_public(_slice_or_422(entry.load(), axis, index)))


@router.delete(
    "/{field_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    responses=ERRORS,
    summary="Forget an imported field",
)
def delete_field(field_id: str, store: FieldStoreDep) -> Response:
    try:
        store.delete(field_id)
    except FieldNotFound:
        raise _refuse(
            f"no field {field_id!r} (unknown, or expired)", "/id", status.HTTP_404_NOT_FOUND
        ) from None
    return Response(status_code=status.HTTP_204_NO_CONTENT)
