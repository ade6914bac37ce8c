"""``/api/deformations``: an imported frame deformed by a scene's flow, as a background job
(poll and cancel at ``/api/jobs/{id}``; the result is the deformed frame), and
``/api/deformations/preview``: one slice of the deformed density at once, for the editor."""

from fastapi import APIRouter, Response, status

from app.core.dependencies import FieldCacheDep, JobManagerDep, SettingsDep
from app.core.json_limits import scene_body_limit
from app.core.limited_body import body_limited_route
from app.core.responses import job_accepted
from app.models.deformations import (
    DeformationCreate,
    DeformationPreviewCreate,
    DeformationPreviewPublic,
)
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.services import deformations

router = APIRouter(
    prefix="/deformations",
    tags=["deformations"],
    route_class=body_limited_route(scene_body_limit),
)

ERRORS = {
    code: {"model": ErrorPublic}
    for code in (
        status.HTTP_404_NOT_FOUND,
        status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
        status.HTTP_422_UNPROCESSABLE_ENTITY,
    )
}


@router.post(
    "",
    summary="Deform an imported frame by a scene's flow (background job)",
    status_code=status.HTTP_202_ACCEPTED,
    responses={
        status.HTTP_202_ACCEPTED: {"model": JobPublic, "description": "The job was started."},
        status.HTTP_429_TOO_MANY_REQUESTS: {"model": ErrorPublic},
        status.HTTP_503_SERVICE_UNAVAILABLE: {"model": ErrorPublic},
        **ERRORS,
    },
)
def create_deformation(
    body: DeformationCreate, settings: SettingsDep, jobs: JobManagerDep, cache: FieldCacheDep
) -> Response:
    """Checks the field, scene and format at once (4xx naming the member), then starts."""
    return job_accepted(deformations.start(body, settings, jobs, cache))


@router.post(
    "/preview",
    response_model=DeformationPreviewPublic,
    summary="One slice of an imported frame's scalar deformed by a scene's flow, at once",
    responses=ERRORS,
)
def preview_deformation(
    body: DeformationPreviewCreate, settings: SettingsDep, cache: FieldCacheDep
) -> DeformationPreviewPublic:
    """Plain ``def``: the work takes a thread of the pool, not the event loop."""
    return deformations.preview(body, settings, cache)
