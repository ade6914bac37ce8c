"""``/api/projections``: fit free jet particles to a velocity field, as a background job.

The field is either one imported before (``?field=<id>`` from ``POST
/api/fields``, empty body) or the field file itself as the raw body (NPZ,
VTI, VDB, FGA or VF, with ``?format=``); options are query parameters.  The
answer is 202 with a job (poll ``/api/jobs/{id}``, cancel with DELETE); its
result is the fitted scene (``.jetfield.json``) and its report is the
projection report plus what the editor draws: the sigma sweep (``sweep``) and
the error slice (``errorSlice``, an 8-bit image like ``/api/fields`` slices).
"""

from __future__ import annotations

import json
import math
from typing import Literal

import numpy as np
from fastapi import APIRouter, Query, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from app.errors import ApiError
from app.field_store import FieldStoreDep
from app.jobs import ExpectedJobError, JobContext, JobManagerDep, JobResult, JobsFull, snapshot_dict
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.routers.fields import (
    MAX_UPLOAD_BYTES,
    FieldFormat,
    image_public,
    parse_field,
    stored_field,
)
from jetsolve.field.grid_field import GridField
from jetsolve.fit.field_summary import scalar_image
from jetsolve.fit.projection import ProjectionOptions, ProjectionResult, project

router = APIRouter(prefix="/projections", tags=["projections"])

__all__ = ["MAX_UPLOAD_BYTES", "router", "job_report"]


def json_safe(value):
    """The report with NaN and infinities as None (JSON has neither; CG fits report a NaN condition)."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def job_report(result: ProjectionResult, data: GridField) -> dict:
    """The projection report, the sigma sweep rows, the error slice (3D: the middle z slice), the baseline's divergence."""
    err = result.error_slice
    z = data.grid.resolution[2] // 2 if data.dim == 3 else 0
    lo, hi = data.grid.bounds_min, data.grid.bounds_max
    error_slice = {
        "axis": "z",
        "index": int(z),
        "count": int(data.grid.resolution[2]) if data.dim == 3 else 1,
        "coordinate": float(data.grid.axis(2)[z]) if data.dim == 3 else 0.0,
        "uAxis": "x",
        "vAxis": "y",
        "uRange": [float(lo[0]), float(hi[0])],
        "vRange": [float(lo[1]), float(hi[1])],
        "image": image_public(scalar_image(err)).model_dump(by_alias=True),
    }
    sweep = [
        {
            "sigma": r.sigma,
            "ratio": r.ratio,
            "holdoutError": r.holdout_error,
            "trainError": r.train_error,
            "condition": r.condition,
        }
        for r in result.sweep
    ]
    return json_safe(
        {
            **result.report,
            "baseline": baseline_divergence(data, result.report["baseline"]),
            "sweep": sweep,
            "errorSlice": error_slice,
            "field": {"resolution": list(data.grid.resolution)},
        }
    )


def baseline_divergence(data: GridField, baseline: dict) -> dict:
    """The baseline's numbers plus its finite-difference divergence (the downsampled grid is not divergence-free)."""
    up = data.resampled(tuple(baseline["resolution"])).resampled(data.grid.resolution)
    div = np.abs(up.divergence())
    return {**baseline, "divergenceFdMax": float(div.max()), "divergenceFdMean": float(div.mean())}


def _options(**kwargs) -> ProjectionOptions:
    try:
        return ProjectionOptions(**kwargs)
    except ValueError as exc:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "", str(exc)) from exc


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
    summary="Project a field (imported, or uploaded as the body) onto jet particles (background job)",
)
async def create_projection(
    request: Request,
    jobs: JobManagerDep,
    store: FieldStoreDep,
    field: str | None = Query(
        default=None, description="id of a field imported with POST /api/fields (then no body)"
    ),
    format: FieldFormat | None = Query(
        default=None, description="format of the uploaded field file (with a body)"
    ),
    layout: Literal["grid", "poisson", "adaptive"] = "grid",
    particles: int | None = Query(default=None, ge=1, le=200_000),
    spacing: float | None = Query(default=None, gt=0),
    sigma: float | None = Query(default=None, gt=0, description="kernel size; omit for automatic"),
    order: int = Query(
        default=0, ge=0, le=1, description="0: 0-jets (momentum), 1: 1-jets (momentum and mu)"
    ),
    ridge: float = Query(default=1e-8, ge=0),
    method: Literal["auto", "sparse", "matrix-free"] = Query(
        default="auto",
        description="least-squares solver: sparse design matrix, matrix-free CGLS, or by size",
    ),
) -> JSONResponse:
    options = _options(
        layout=layout,
        particles=particles,
        spacing=spacing,
        sigma=sigma,
        order=order,
        ridge=ridge,
        method=method,
    )
    body = await request.body()
    if len(body) > MAX_UPLOAD_BYTES:
        raise ApiError(
            status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
            "",
            f"field file is {len(body):,} bytes; the limit is {MAX_UPLOAD_BYTES:,}",
        )
    if field is not None:
        if body:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY,
                "/field",
                "give either field (an imported field's id) or a file as the body, not both",
            )
        entry = stored_field(store, field)
        data = await run_in_threadpool(entry.load)
        load = lambda: data  # noqa: E731 - already read
    else:
        if not body:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY,
                "",
                "the request body must be the field file; it is empty (or give field=<id>)",
            )
        if format is None:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY,
                "/format",
                "format is required with a field file as the body",
            )
        load = lambda: parse_field(body, format).data  # noqa: E731 - parsed in the job, off the event loop

    def work(ctx: JobContext) -> JobResult:
        try:
            grid = load()
            result = project(grid, options, progress=ctx.progress, should_stop=ctx.should_stop)
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
        out = ctx.workdir / "projection.jetfield.json"
        out.write_text(
            json.dumps(result.scene_document(grid.grid.bounds_min, grid.grid.bounds_max))
        )
        return JobResult(out, out.name, "application/json", job_report(result, grid))

    try:
        snap = jobs.submit("projection", work)
    except JobsFull as exc:
        raise ApiError(status.HTTP_429_TOO_MANY_REQUESTS, "", str(exc)) from exc
    job = JobPublic(**snapshot_dict(snap), result_url=f"/api/jobs/{snap.id}/result")
    return JSONResponse(
        status_code=status.HTTP_202_ACCEPTED,
        content=job.model_dump(by_alias=True),
        headers={"Location": f"/api/jobs/{snap.id}"},
    )
