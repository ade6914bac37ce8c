"""``/api/jobs``: status, progress and ETA of background jobs, cancel, and their files."""

from fastapi import APIRouter, status
from fastapi.responses import FileResponse

from app.errors import ApiError
from app.jobs import JobManagerDep, JobNotFound, JobSnapshot, snapshot_dict
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic

router = APIRouter(prefix="/jobs", tags=["jobs"])

NOT_FOUND = {status.HTTP_404_NOT_FOUND: {"model": ErrorPublic}}


def _public(snap: JobSnapshot) -> JobPublic:
    url = f"/api/jobs/{snap.id}/result" if snap.status == "done" else None
    return JobPublic(**snapshot_dict(snap), result_url=url)


def _not_found(job_id: str) -> ApiError:
    return ApiError(status.HTTP_404_NOT_FOUND, "/id", f"no job {job_id!r} (unknown, or removed)")


@router.get(
    "/{job_id}",
    response_model=JobPublic,
    summary="A job's status, progress and ETA",
    responses=NOT_FOUND,
)
def get_job(job_id: str, jobs: JobManagerDep) -> JobPublic:
    try:
        return _public(jobs.get(job_id))
    except JobNotFound:
        raise _not_found(job_id) from None


@router.delete(
    "/{job_id}",
    response_model=JobPublic,
    summary="Cancel a job, or remove a finished one",
    responses=NOT_FOUND,
)
def delete_job(job_id: str, jobs: JobManagerDep) -> JobPublic:
    """A queued or running job is cancelled (``cancelRequested``); a finished one is removed with its file."""
    try:
        return _public(jobs.cancel(job_id))
    except JobNotFound:
        raise _not_found(job_id) from None


@router.get(
    "/{job_id}/result",
    summary="The file a finished job wrote",
    responses={**NOT_FOUND, status.HTTP_409_CONFLICT: {"model": ErrorPublic}},
    response_class=FileResponse,
)
def get_job_result(job_id: str, jobs: JobManagerDep) -> FileResponse:
    try:
        snap, result = jobs.result(job_id)
    except JobNotFound:
        raise _not_found(job_id) from None
    if result is None:
        why = f": {snap.error}" if snap.error else ""
        raise ApiError(
            status.HTTP_409_CONFLICT, "/id", f"job {job_id!r} is {snap.status}, it has no file{why}"
        )
    return FileResponse(result.path, media_type=result.media_type, filename=result.filename)
