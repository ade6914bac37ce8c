"""``/api/fields``: import a velocity field file and preview it before projecting it.

``POST /api/fields?format=npz`` takes the file as the raw body, reads it, keeps its samples for
a while (the field cache) and answers with the preview: grid, box, speeds, finite-difference
divergence, the middle slice (speed and divergence images, streamlines).
``GET /api/fields/{id}/slice`` gives another slice; ``POST /api/projections?field={id}`` fits
it.
"""

from typing import Literal

from fastapi import APIRouter, Query, Request, Response, status
from fastapi.concurrency import run_in_threadpool

from app.core.dependencies import FieldCacheDep
from app.core.limited_body import read_upload
from app.core.number_limits import INT64_MAX
from app.models.errors import ErrorPublic
from app.models.fields import FieldFormat, FieldPublic, SlicePublic
from app.services import fields

router = APIRouter(prefix="/fields", tags=["fields"])

ERRORS = {code: {"model": ErrorPublic} for code in (404, 413, 422)}


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=FieldPublic,
    responses=ERRORS,
    summary="Import a field file (raw body) and preview it",
)
async def create_field(
    request: Request,
    cache: FieldCacheDep,
    format: FieldFormat = Query(description="format of the uploaded file"),
    name: str = Query(default="", max_length=200, description="the file's name, shown back"),
    axis: Literal["x", "y", "z"] | None = Query(
        default=None, description="slice axis of the preview (3D; default z)"
    ),
    index: int | None = Query(
        default=None, ge=0, le=INT64_MAX, description="slice index (default the middle)"
    ),
) -> FieldPublic:
    body = await read_upload(request, fields.MAX_UPLOAD_BYTES, "the field file")
    return await run_in_threadpool(fields.import_field, cache, body, format, name, axis, index)


@router.get(
    "/{field_id}/slice",
    response_model=SlicePublic,
    responses=ERRORS,
    summary="Another slice of an imported field",
)
async def get_slice(
    field_id: str,
    cache: FieldCacheDep,
    axis: Literal["x", "y", "z"] | None = None,
    index: int | None = Query(default=None, ge=0, le=INT64_MAX),
) -> SlicePublic:
    return await run_in_threadpool(fields.slice_of, cache, field_id, axis, index)


@router.delete(
    "/{field_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    responses=ERRORS,
    summary="Forget an imported field",
)
def delete_field(field_id: str, cache: FieldCacheDep) -> Response:
    fields.forget(cache, field_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)
