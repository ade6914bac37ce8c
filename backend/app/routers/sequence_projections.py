"""``/api/sequence-projections``: every frame of a folder on the server's disk fitted to .jetz.

``folder`` (and ``output``, default ``<folder>/jetz``) are relative to the server's sequence
root (``JETFIELD_SEQUENCE_ROOT``); a path outside it is refused at ``/folder`` or ``/output``.
The answer is 202 with a job: poll ``/api/jobs/{id}`` for the frames done (``progress``, ETA),
cancel with DELETE (the frames written so far stay; a new job skips them). The job's result is
the run's ``report.json``.
"""

from fastapi import APIRouter, Query, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from app.core.dependencies import JobManagerDep, SettingsDep
from app.core.responses import job_accepted
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.services import sequence_projections

router = APIRouter(prefix="/sequence-projections", tags=["projections"])


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=JobPublic,
    responses={
        404: {"model": ErrorPublic},
        422: {"model": ErrorPublic},
        429: {"model": ErrorPublic},
    },
    summary="Project every frame of a folder on the server to .jetz files (background job)",
)
async def create_sequence_projection(
    jobs: JobManagerDep,
    settings: SettingsDep,
    folder: str = Query(
        max_length=1024, description="folder of frames, relative to the sequence root"
    ),
    ratio: float = Query(
        default=10.0,
        gt=1,
        le=1e6,
        allow_inf_nan=False,
        description="each .jetz file R:1 against the frame's raw float32 samples",
    ),
    output: str | None = Query(
        default=None,
        max_length=1024,
        description="output folder, relative to the sequence root (default <folder>/jetz)",
    ),
    pattern: str = Query(
        default="*", max_length=256, description="file name pattern of the frames (e.g. *.vdb)"
    ),
) -> JSONResponse:
    job = await run_in_threadpool(
        sequence_projections.plan, settings, folder, ratio, output, pattern
    )
    return job_accepted(sequence_projections.start(jobs, settings, job))
