"""``/api/exports``: sample a scene's field into a file (NPZ, FGA, VF, VDB, VTI) or a particle list.

Small grids (at most ``JOB_THRESHOLD_VOXELS``) and particle lists are answered
at once with the file (``Content-Disposition: attachment``) and the export
report as JSON in the ``X-Jetfield-Report`` header; bigger grids become a
background job (202 with the job, poll ``/api/jobs/{id}``).  VDB needs the
OpenVDB binding: without it the answer is 503 with the reason, and
``GET /api/exports/formats`` says so beforehand.
"""

from __future__ import annotations

import json
import re
import tempfile
from pathlib import Path

import numpy as np
from fastapi import APIRouter, Response, status
from fastapi.responses import JSONResponse

from app.deps import SettingsDep
from app.errors import ApiError
from app.jobs import ExpectedJobError, JobContext, JobManagerDep, JobResult, JobsFull, snapshot_dict
from app.limits import particle_count_problem
from app.models.errors import ErrorPublic
from app.models.exports import (
    AxisPresetPublic,
    ExportCreate,
    FormatPublic,
    FormatsPublic,
    JobPublic,
    VdbPublic,
)
from app.settings import Settings
from jetsolve.errors import SceneError
from jetsolve.export.fields import export_field
from jetsolve.export.guides import write_streamlines
from jetsolve.field.sampling import GridSpec
from jetsolve.formats import FORMATS, PRESETS, VdbUnavailable, get_format, vdb_status
from jetsolve.formats.particles import particle_table, write_particles_csv, write_particles_json
from jetsolve.scene.pipeline import SceneSolution, solve_scene

router = APIRouter(prefix="/exports", tags=["exports"])

#: Grids with more voxels than this run as background jobs.
JOB_THRESHOLD_VOXELS = 64**3
#: Largest grid the server samples.
MAX_VOXELS = 256**3
#: Most samples per axis.
MAX_RESOLUTION = 1024
REPORT_HEADER = "X-Jetfield-Report"
#: Longest report header sent (servers and proxies limit header sizes).
MAX_REPORT_HEADER = 8000
AXIS_NAMES = "xyz"


def _axis_map(preset) -> list[str]:
    return [("-" if s < 0 else "") + AXIS_NAMES[k] for k, s in zip(preset.source, preset.sign)]


@router.get(
    "/formats",
    response_model=FormatsPublic,
    summary="Export formats, host presets and VDB availability",
)
def list_formats() -> FormatsPublic:
    """What the Export dialog may offer; VDB is marked unavailable (with the reason) when the binding is missing."""
    formats = []
    for spec in FORMATS.values():
        available, reason = spec.status()
        formats.append(
            FormatPublic(
                id=spec.name,
                extension=spec.extension,
                label=spec.label,
                kind=spec.kind,
                needs3d=spec.needs_3d,
                max_size=spec.max_size,
                media_type=spec.media_type,
                available=available,
                reason=reason,
                notes=spec.notes,
            )
        )
    presets = [
        AxisPresetPublic(
            id=p.name,
            description=p.description,
            up_axis=p.up_axis,
            handedness=p.handedness,
            units=p.units,
            grid_name=p.grid_name,
            length_scale=p.scale,
            axis_map=_axis_map(p),
        )
        for p in PRESETS.values()
    ]
    vdb = vdb_status()
    return FormatsPublic(
        formats=formats,
        presets=presets,
        vdb=VdbPublic(available=vdb.available, reason=vdb.reason),
        job_threshold_voxels=JOB_THRESHOLD_VOXELS,
        max_voxels=MAX_VOXELS,
        max_resolution=MAX_RESOLUTION,
    )


def _check_particle_count(scene: dict, settings: Settings) -> None:
    problem = particle_count_problem(
        scene.get("particles"), settings.max_particles, settings.max_free_particles
    )
    if problem:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "/scene/particles", problem)


def _solve(body: ExportCreate, settings: Settings) -> SceneSolution:
    try:
        return solve_scene(body.scene, max_constrained=settings.max_particles)
    except SceneError as exc:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY, "/scene" + exc.path, exc.message
        ) from exc


def _grid(body: ExportCreate, solution: SceneSolution) -> GridSpec:
    d = solution.scene.dim
    if body.resolution is None:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            "/resolution",
            f"format {body.format!r} needs a resolution",
        )
    if len(body.resolution) != d:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            "/resolution",
            f"a {d}D scene needs {d} resolution entries, got {len(body.resolution)}",
        )
    if min(body.resolution) < 1 or max(body.resolution) > MAX_RESOLUTION:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            "/resolution",
            f"resolution entries must be in [1, {MAX_RESOLUTION}], got {body.resolution}",
        )
    voxels = int(np.prod(body.resolution))
    if voxels > MAX_VOXELS:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            "/resolution",
            f"at most {MAX_VOXELS} voxels, got {voxels}",
        )
    if body.bounds is None:
        lo, hi = solution.scene.bounds_min, solution.scene.bounds_max
    else:
        lo, hi = body.bounds.min, body.bounds.max
        if len(lo) != d or len(hi) != d:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY,
                "/bounds",
                f"a {d}D scene needs bounds with {d} entries each",
            )
    try:
        return GridSpec(body.resolution, lo, hi)
    except ValueError as exc:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "/bounds", str(exc)) from exc


def _filename(body: ExportCreate) -> str:
    name = body.scene.get("name") if isinstance(body.scene.get("name"), str) else ""
    slug = re.sub(r"[^A-Za-z0-9_-]+", "-", name).strip("-")[:60] or "field"
    suffix = "" if body.preset == "identity" else f"-{body.preset}"
    return f"{slug}{suffix}{get_format(body.format).extension}"


def _write(
    body: ExportCreate,
    solution: SceneSolution,
    grid: GridSpec | None,
    workdir: Path,
    progress=None,
    should_stop=None,
) -> JobResult:
    """Write the export into ``workdir``; expected failures raise ExpectedJobError or VdbUnavailable."""
    spec = get_format(body.format)
    path = workdir / _filename(body)
    if spec.kind == "lines":
        try:
            report = write_streamlines(solution, path, spec.name, body.preset)
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
    elif spec.kind == "particles":
        try:
            table = particle_table(solution.field, PRESETS[body.preset])
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
        (write_particles_csv if spec.name == "csv" else write_particles_json)(path, table)
        report = {
            "format": spec.name,
            "particles": int(len(table.sigma)),
            "preset": body.preset,
            "bytes": path.stat().st_size,
        }
    else:
        try:
            report = export_field(
                solution.field,
                grid,
                path,
                format=spec.name,
                preset=body.preset,
                normalize=body.normalize,
                vti_arrays=tuple(body.vti_arrays),
                vti_encoding=body.vti_encoding,
                progress=progress,
                should_stop=should_stop,
            ).to_dict()
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
        report["path"] = path.name
    report["solve"] = solution.report()
    return JobResult(path, path.name, spec.media_type, report)


def _report_header(report: dict) -> str:
    """The report as compact JSON; the solve part is dropped past ``MAX_REPORT_HEADER`` characters."""
    text = json.dumps(report, separators=(",", ":"))
    if len(text) > MAX_REPORT_HEADER:
        text = json.dumps(
            {**{k: v for k, v in report.items() if k != "solve"}, "solveOmitted": True},
            separators=(",", ":"),
        )
    return text


def _check_available(body: ExportCreate) -> None:
    available, reason = get_format(body.format).status()
    if not available:
        raise ApiError(
            status.HTTP_503_SERVICE_UNAVAILABLE,
            "/format",
            f"{body.format} export is unavailable: {reason}",
        )


@router.post(
    "",
    summary="Export a scene's field to a file (directly, or as a background job for big grids)",
    responses={
        status.HTTP_200_OK: {
            "description": "The file; the report is JSON in the X-Jetfield-Report header.",
            "content": {"application/octet-stream": {}},
        },
        status.HTTP_202_ACCEPTED: {
            "model": JobPublic,
            "description": "A background job was started.",
        },
        status.HTTP_422_UNPROCESSABLE_ENTITY: {"model": ErrorPublic},
        status.HTTP_429_TOO_MANY_REQUESTS: {"model": ErrorPublic},
        status.HTTP_503_SERVICE_UNAVAILABLE: {"model": ErrorPublic},
    },
)
def create_export(body: ExportCreate, settings: SettingsDep, jobs: JobManagerDep) -> Response:
    """Solve the scene, then sample and write it; plain ``def``: runs in the thread pool."""
    _check_available(body)
    _check_particle_count(body.scene, settings)
    solution = _solve(body, settings)
    spec = get_format(body.format)
    grid = _grid(body, solution) if spec.kind == "grid" else None
    if grid is None or int(np.prod(grid.resolution)) <= JOB_THRESHOLD_VOXELS:
        with tempfile.TemporaryDirectory(prefix="jetfield-export-") as tmp:
            try:
                result = _write(body, solution, grid, Path(tmp))
            except ExpectedJobError as exc:
                raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "", str(exc)) from exc
            except VdbUnavailable as exc:
                raise ApiError(status.HTTP_503_SERVICE_UNAVAILABLE, "/format", str(exc)) from exc
            content = result.path.read_bytes()
        headers = {
            "Content-Disposition": f'attachment; filename="{result.filename}"',
            REPORT_HEADER: _report_header(result.report),
        }
        return Response(content=content, media_type=result.media_type, headers=headers)

    def work(ctx: JobContext) -> JobResult:
        try:
            return _write(
                body,
                solution,
                grid,
                ctx.workdir,
                progress=ctx.progress,
                should_stop=ctx.should_stop,
            )
        except VdbUnavailable as exc:
            raise ExpectedJobError(str(exc)) from exc

    try:
        snap = jobs.submit(f"export-{spec.name}", work)
    except JobsFull as exc:
        raise ApiError(status.HTTP_429_TOO_MANY_REQUESTS, "", str(exc)) from exc
    job = JobPublic(**snapshot_dict(snap), result_url=f"/api/jobs/{snap.id}/result")
    return JSONResponse(
        status_code=status.HTTP_202_ACCEPTED,
        content=job.model_dump(by_alias=True),
        headers={"Location": f"/api/jobs/{snap.id}"},
    )
