"""``/api/dynamics`` (a run of the particles' motion, every frame) and ``/api/sequences`` (a frame
range of the moving field written as a background job; poll and cancel at ``/api/jobs/{id}``)."""

from fastapi import APIRouter, Response, status

from app.core.dependencies import JobManagerDep, SettingsDep
from app.core.json_limits import scene_body_limit
from app.core.limited_body import body_limited_route
from app.core.responses import job_accepted
from app.models.dynamics import DynamicsCreate, DynamicsPublic, SequenceCreate
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.services.dynamics import run_dynamics
from app.services.sequences import export_sequence_job

router = APIRouter(tags=["dynamics"], route_class=body_limited_route(scene_body_limit))

ERRORS = {
    status.HTTP_413_REQUEST_ENTITY_TOO_LARGE: {"model": ErrorPublic},
    status.HTTP_422_UNPROCESSABLE_ENTITY: {"model": ErrorPublic},
}


@router.post(
    "/dynamics",
    response_model=DynamicsPublic,
    summary="Run the Hamiltonian dynamics of a scene's solved particles; every step a frame",
    responses=ERRORS,
)
def create_dynamics(body: DynamicsCreate, settings: SettingsDep) -> DynamicsPublic:
    """Plain ``def``: the run takes a thread of the pool, not the event loop."""
    return run_dynamics(body, settings)


@router.post(
    "/sequences",
    summary="Export a frame range of the scene's moving field as a background job",
    status_code=status.HTTP_202_ACCEPTED,
    responses={
        status.HTTP_202_ACCEPTED: {"model": JobPublic, "description": "The job was started."},
        status.HTTP_429_TOO_MANY_REQUESTS: {"model": ErrorPublic},
        status.HTTP_503_SERVICE_UNAVAILABLE: {"model": ErrorPublic},
        **ERRORS,
    },
)
def create_sequence(body: SequenceCreate, settings: SettingsDep, jobs: JobManagerDep) -> Response:
    """Checks the scene, grid and frames at once (422 naming the field), then starts the job."""
    return job_accepted(export_sequence_job(body, settings, jobs))
