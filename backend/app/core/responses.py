"""Answers shared by several routers: a background job as JSON, and the 202 that starts one."""

from fastapi import status
from fastapi.responses import JSONResponse

from app.jobs import JobSnapshot, snapshot_dict
from app.models.exports import JobPublic

JOBS_PREFIX = "/api/jobs"


def job_public(snapshot: JobSnapshot) -> JobPublic:
    """The job as ``GET /api/jobs/{id}`` shows it (``resultUrl`` once it is done)."""
    url = f"{JOBS_PREFIX}/{snapshot.id}/result" if snapshot.status == "done" else None
    return JobPublic(**snapshot_dict(snapshot), result_url=url)


def job_accepted(snapshot: JobSnapshot) -> JSONResponse:
    """202 with the new job, where its file will be (``resultUrl``) and where to poll it."""
    job = JobPublic(**snapshot_dict(snapshot), result_url=f"{JOBS_PREFIX}/{snapshot.id}/result")
    return JSONResponse(
        status_code=status.HTTP_202_ACCEPTED,
        content=job.model_dump(by_alias=True),
        headers={"Location": f"{JOBS_PREFIX}/{snapshot.id}"},
    )
