"""``/api/projections``: fit free jet particles to an uploaded velocity field, as a background job.

The request body is the field file itself (NPZ, VTI, VDB, FGA or VF, raw bytes);
options are query parameters.  The answer is 202 with a job (poll
``/api/jobs/{id}``, cancel with DELETE); its result is the fitted scene
(``.jetfield.json``) and its report is the projection report.
"""

from __future__ import annotations

import json
from typing import Literal

from fastapi import APIRouter, Query, Request, status
from fastapi.responses import JSONResponse
from jetsolve.formats import read_field
from jetsolve.gridfield import GridField
from jetsolve.projection import ProjectionOptions, project

from app.errors import ApiError
from app.jobs import ExpectedJobError, JobContext, JobManagerDep, JobResult, JobsFull, snapshot_dict
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic

router = APIRouter(prefix="/projections", tags=["projections"])

#: Largest field file accepted (bytes).
MAX_UPLOAD_BYTES = 256 * 1024 * 1024


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=JobPublic,
    responses={413: {"model": ErrorPublic}, 422: {"model": ErrorPublic}, 429: {"model": ErrorPublic}},
    summary="Project an uploaded field onto jet particles (background job)",
)
async def create_projection(
    request: Request,
    jobs: JobManagerDep,
    format: Literal["npz", "vti", "vdb", "fga", "vf"] = Query(description="format of the uploaded field file"),
    layout: Literal["grid", "poisson", "adaptive"] = "grid",
    particles: int | None = Query(default=None, ge=1, le=200_000),
    spacing: float | None = Query(default=None, gt=0),
    sigma: float | None = Query(default=None, gt=0, description="kernel size; omit for automatic"),
    order: Literal[0, 1] = 0,
    ridge: float = Query(default=1e-8, ge=0),
) -> JSONResponse:
    body = await request.body()
    if len(body) > MAX_UPLOAD_BYTES:
        raise ApiError(status.HTTP_413_REQUEST_ENTITY_TOO_LARGE, "", f"field file is {len(body):,} bytes; the limit is {MAX_UPLOAD_BYTES:,}")
    if not body:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "", "the request body must be the field file; it is empty")
    try:
        options = ProjectionOptions(layout=layout, particles=particles, spacing=spacing, sigma=sigma, order=order, ridge=ridge)
    except ValueError as exc:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "", str(exc)) from exc

    def work(ctx: JobContext) -> JobResult:
        source = ctx.workdir / f"input.{format}"
        source.write_bytes(body)
        try:
            imported = read_field(source, format=format)
            data = GridField(imported.velocity, imported.bounds_min, imported.bounds_max)
            result = project(data, options, progress=ctx.progress, should_stop=ctx.should_stop)
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
        out = ctx.workdir / "projection.jetfield.json"
        out.write_text(json.dumps(result.scene_document(data.grid.bounds_min, data.grid.bounds_max)))
        return JobResult(out, out.name, "application/json", result.report)

    try:
        snap = jobs.submit("projection", work)
    except JobsFull as exc:
        raise ApiError(status.HTTP_429_TOO_MANY_REQUESTS, "", str(exc)) from exc
    job = JobPublic(**snapshot_dict(snap), result_url=f"/api/jobs/{snap.id}/result")
    return JSONResponse(status_code=status.HTTP_202_ACCEPTED, content=job.model_dump(by_alias=True), headers={"Location": f"/api/jobs/{snap.id}"})

