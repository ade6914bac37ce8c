"""``/api/projections``: fit free jet particles to a velocity field, as a background job.

The field is either one imported before (``?field=<id>`` from ``POST /api/fields``, empty
body) or the field file itself as the raw body (NPZ, VTI, VDB, FGA or VF, with ``?format=``);
options are query parameters. The answer is 202 with a job (poll ``/api/jobs/{id}``, cancel
with DELETE); its result is the fitted scene (``.jetfield.json``) and its report is the
projection report plus the sigma sweep (``sweep``) and the error slice (``errorSlice``).
"""

from typing import Literal

from fastapi import APIRouter, Query, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from app.core.dependencies import FieldCacheDep, JobManagerDep
from app.core.number_limits import MAX_COORDINATE
from app.core.responses import job_accepted
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.models.fields import FieldFormat
from app.services import projections

router = APIRouter(prefix="/projections", tags=["projections"])


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=JobPublic,
    responses={
        404: {"model": ErrorPublic},
        413: {"model": ErrorPublic},
        422: {"model": ErrorPublic},
        429: {"model": ErrorPublic},
    },
    summary=(
        "Project a field (imported, or uploaded as the body) onto jet particles (background job)"
    ),
)
async def create_projection(
    request: Request,
    jobs: JobManagerDep,
    cache: FieldCacheDep,
    field: str | None = Query(
        default=None, description="id of a field imported with POST /api/fields (then no body)"
    ),
    format: FieldFormat | None = Query(
        default=None, description="format of the uploaded field file (with a body)"
    ),
    layout: Literal["grid", "poisson", "adaptive"] = "grid",
    particles: int | None = Query(default=None, ge=1, le=200_000),
    spacing: float | None = Query(default=None, gt=0, le=MAX_COORDINATE, allow_inf_nan=False),
    sigma: float | None = Query(
        default=None,
        gt=0,
        le=MAX_COORDINATE,
        allow_inf_nan=False,
        description="kernel size; omit for automatic",
    ),
    order: int = Query(
        default=0, ge=0, le=1, description="0: 0-jets (momentum), 1: 1-jets (momentum and mu)"
    ),
    ridge: float = Query(default=1e-8, ge=0, le=MAX_COORDINATE, allow_inf_nan=False),
    method: Literal["auto", "sparse", "matrix-free"] = Query(
        default="auto",
        description="least-squares solver: sparse design matrix, matrix-free CGLS, or by size",
    ),
) -> JSONResponse:
    fit = projections.options(
        layout=layout,
        particles=particles,
        spacing=spacing,
        sigma=sigma,
        order=order,
        ridge=ridge,
        method=method,
    )
    body = await request.body()
    snapshot = await run_in_threadpool(
        projections.start, jobs, cache, fit, body, field_id=field, format=format
    )
    return job_accepted(snapshot)
