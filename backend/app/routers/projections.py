"""``/api/projections``: fit free jet particles to a velocity field, as a background job.

The field is either one imported before (``?field=<id>`` from ``POST /api/fields``, empty
body) or the field file itself as the raw body (NPZ, VTI, VDB, FGA or VF, with ``?format=``);
options are query parameters. The answer is 202 with a job (poll ``/api/jobs/{id}``, cancel
with DELETE); its result is the fitted scene (``.jetfield.json``) and its report is the
projection report plus the sigma sweep (``sweep``), the error slice (``errorSlice``) and, for
a 3D field, the error volume the editor slices (``errorVolume``).

``particles`` may not pass the most a scene holds (``max_free_particles``) nor, for an
imported field, its number of samples (a fit has no more data than that). ``ratio`` fits the
.jetz file's bytes instead (grid layout; the server chooses the particles and, unless
``order`` is given, the order), and may not ask for more particles than a scene holds.
"""

from typing import Literal

from fastapi import APIRouter, Query, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from app.core.dependencies import FieldCacheDep, JobManagerDep, SettingsDep
from app.core.errors import Invalid
from app.core.limited_body import read_upload
from app.core.number_limits import MAX_COORDINATE
from app.core.responses import job_accepted
from app.field_cache import FieldCache
from app.models.errors import ErrorPublic
from app.models.exports import JobPublic
from app.models.fields import FieldFormat
from app.services import fields, projections
from jetsolve import machine_cores

router = APIRouter(prefix="/projections", tags=["projections"])

#: The largest ratio asked for (a file of a few hundred bytes at most raw sizes past it).
MAX_RATIO = 1e6


def check_particles(particles: int | None, most: int, cache: FieldCache, field: str | None) -> None:
    """:class:`Invalid` at ``/particles`` past ``most`` or past the imported field's samples."""
    if particles is None:
        return
    if particles > most:
        raise Invalid(
            f"particles must be <= {most:,} (the most a scene holds), got {particles:,}",
            path="/particles",
        )
    if field is not None:
        samples = 1
        for n in cache.get(field).summary.resolution:
            samples *= int(n)
        if particles > samples:
            raise Invalid(
                f"particles must be <= {samples:,}, the samples of field {field!r}, "
                f"got {particles:,}",
                path="/particles",
            )


def check_ratio_options(layout: str, particles: int | None, spacing: float | None) -> None:
    """:class:`Invalid` for options a ratio fit chooses itself or cannot store in its bytes."""
    if layout != "grid":
        raise Invalid(
            f"a ratio fit uses the grid layout (its positions cost no bytes), got {layout!r}",
            path="/layout",
        )
    for name, value in (("particles", particles), ("spacing", spacing)):
        if value is not None:
            raise Invalid(
                f"{name} is chosen by the ratio: leave it out of a ratio fit (got {value:g})",
                path=f"/{name}",
            )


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
    settings: SettingsDep,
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
    order: int | None = Query(
        default=None,
        ge=0,
        le=1,
        description=(
            "0: 0-jets (momentum), 1: 1-jets (momentum and mu); default 0, or with a ratio the "
            "order with the smaller held-out error"
        ),
    ),
    ratio: float | None = Query(
        default=None,
        gt=1,
        le=MAX_RATIO,
        allow_inf_nan=False,
        description=(
            "fit the lattice and sigma whose .jetz file is R:1 against the raw float32 samples "
            "(grid layout; no particles or spacing)"
        ),
    ),
    precision: Literal["float32", "float16"] = Query(
        default="float32", description="the .jetz file's numbers"
    ),
    ridge: float = Query(default=1e-8, ge=0, le=MAX_COORDINATE, allow_inf_nan=False),
    method: Literal["auto", "sparse", "matrix-free"] = Query(
        default="auto",
        description="least-squares solver: sparse design matrix, matrix-free CGLS, or by size",
    ),
) -> JSONResponse:
    if ratio is not None:
        check_ratio_options(layout, particles, spacing)
    fit = projections.options(
        layout=layout,
        particles=particles,
        spacing=spacing,
        sigma=sigma,
        order=order or 0,
        ridge=ridge,
        method=method,
        precision=precision,
        cores=settings.projection_cores or machine_cores(),
    )
    check_particles(particles, settings.max_free_particles, cache, field)
    body = await read_upload(request, fields.MAX_UPLOAD_BYTES, "the field file")
    snapshot = await run_in_threadpool(
        projections.start,
        jobs,
        cache,
        fit,
        body,
        field_id=field,
        format=format,
        ratio=ratio,
        orders=(0, 1) if order is None else (order,),
        max_particles=settings.max_free_particles,
    )
    return job_accepted(snapshot)
