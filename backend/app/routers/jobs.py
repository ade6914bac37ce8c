"""``/api/jobs``: status, progress and ETA of background jobs, cancel, and their files."""

from fastapi import APIRouter, status
from fastapi.responses import FileResponse

from app.core.dependencies import JobManagerDep
from app.core.responses import job_public
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic

router = APIRouter(prefix="/jobs", tags=["jobs"])

NOT_FOUND = {status.HTTP_404_NOT_FOUND: {"model": ErrorPublic}}


@router.get(
    "/{job_id}",
    response_model=JobPublic,
    summary="A job's status, progress and ETA",
    responses=NOT_FOUND,
)
def get_job(job_id: str, jobs: JobManagerDep) -> JobPublic:
    return job_public(jobs.get(job_id))


@router.delete(
    "/{job_id}",
    response_model=JobPublic,
    summary="Cancel a job, or remove a finished one",
    responses=NOT_FOUND,
)
def delete_job(job_id: str, jobs: JobManagerDep) -> JobPublic:
    """A queued or running job is cancelled (``cancelRequested``).

    A finished one is removed with its file.
    """
    return job_public(jobs.cancel(job_id))


@router.get(
    "/{job_id}/result",
    summary="The file a finished job wrote",
    responses={**NOT_FOUND, status.HTTP_409_CONFLICT: {"model": ErrorPublic}},
    response_class=FileResponse,
)
def get_job_result(job_id: str, jobs: JobManagerDep) -> FileResponse:
    result = jobs.file(job_id)
    return FileResponse(result.path, media_type=result.media_type, filename=result.filename)
