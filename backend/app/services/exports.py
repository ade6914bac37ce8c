"""Exports of a scene's field: a sampled grid file, a particle list or guide curves.

Small grids (at most ``JOB_THRESHOLD_VOXELS``) and particle and line files are written at once
and handed back whole (:class:`ExportFile`); bigger grids become a background job. VDB needs
the OpenVDB binding: without it the export is :class:`Unavailable` with the reason.
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.core.errors import Invalid, Unavailable
from app.core.limits import check_particle_count
from app.core.number_limits import box_problem
from app.core.settings import Settings
from app.jobs import ExpectedJobError, JobContext, JobManager, JobResult, JobSnapshot
from app.models.exports import (
    AxisPresetPublic,
    ExportCreate,
    FormatPublic,
    FormatsPublic,
    VdbPublic,
)
from jetsolve import (
    FORMATS,
    PRESETS,
    GridSpec,
    SceneError,
    SceneSolution,
    VdbUnavailable,
    export_field,
    get_format,
    particle_table,
    solve_scene,
    vdb_status,
    write_particles_csv,
    write_particles_json,
    write_streamlines,
)

#: Grids with more voxels than this run as background jobs.
JOB_THRESHOLD_VOXELS = 64**3
#: Largest grid the server samples.
MAX_VOXELS = 256**3
#: Most samples per axis.
MAX_RESOLUTION = 1024
AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class ExportFile:
    """An export written at once: the file's bytes, its name and type, and the report."""

    content: bytes
    filename: str
    media_type: str
    report: dict


def _axis_map(preset) -> list[str]:
    return [("-" if s < 0 else "") + AXIS_NAMES[k] for k, s in zip(preset.source, preset.sign)]


def formats() -> FormatsPublic:
    """Every format with whether this server can write it, the host presets and the limits."""
    listed = []
    for spec in FORMATS.values():
        available, reason = spec.status()
        listed.append(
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
        formats=listed,
        presets=presets,
        vdb=VdbPublic(available=vdb.available, reason=vdb.reason),
        job_threshold_voxels=JOB_THRESHOLD_VOXELS,
        max_voxels=MAX_VOXELS,
        max_resolution=MAX_RESOLUTION,
    )


def _check_available(format: str) -> None:
    available, reason = get_format(format).status()
    if not available:
        raise Unavailable(f"{format} export is unavailable: {reason}", path="/format")


def _solve(scene: dict, settings: Settings) -> SceneSolution:
    try:
        return solve_scene(scene, max_constrained=settings.max_particles)
    except SceneError as exc:
        raise Invalid(exc.message, path="/scene" + exc.path) from exc


def _grid(body: ExportCreate, solution: SceneSolution) -> GridSpec:
    """The grid to sample; :class:`Invalid` at ``/resolution`` or ``/bounds`` when refused."""
    if body.resolution is None:
        raise Invalid(f"format {body.format!r} needs a resolution", path="/resolution")
    return sample_grid(body.resolution, body.bounds, solution)


def sample_grid(resolution, bounds, solution: SceneSolution, per: str = "") -> GridSpec:
    """The grid of ``resolution`` over ``bounds`` (the scene's box when None), checked against
    the export limits; :class:`Invalid` at ``/resolution`` or ``/bounds`` when refused.
    ``per`` ends the voxel-limit message (" a frame" for sequences)."""
    d = solution.scene.dim
    if len(resolution) != d:
        raise Invalid(
            f"a {d}D scene needs {d} resolution entries, got {len(resolution)}",
            path="/resolution",
        )
    if min(resolution) < 1 or max(resolution) > MAX_RESOLUTION:
        raise Invalid(
            f"resolution entries must be in [1, {MAX_RESOLUTION}], got {resolution}",
            path="/resolution",
        )
    voxels = int(np.prod(resolution))
    if voxels > MAX_VOXELS:
        raise Invalid(f"at most {MAX_VOXELS} voxels{per}, got {voxels}", path="/resolution")
    if bounds is None:
        lo, hi = solution.scene.bounds_min, solution.scene.bounds_max
    else:
        lo, hi = bounds.min, bounds.max
        if len(lo) != d or len(hi) != d:
            raise Invalid(f"a {d}D scene needs bounds with {d} entries each", path="/bounds")
        narrow = box_problem(lo, hi)  # the scene's box was checked with the scene
        if narrow is not None:
            axis, why = narrow
            raise Invalid(why, path=f"/bounds/max/{axis}")
    try:
        return GridSpec(resolution, lo, hi)
    except ValueError as exc:
        raise Invalid(str(exc), path="/bounds") from exc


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
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> JobResult:
    """Write the export into ``workdir``.

    Expected failures raise ExpectedJobError (a message for the user) or VdbUnavailable.
    """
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


def _write_now(body: ExportCreate, solution: SceneSolution, grid: GridSpec | None) -> ExportFile:
    with tempfile.TemporaryDirectory(prefix="jetfield-export-") as tmp:
        try:
            result = _write(body, solution, grid, Path(tmp))
        except ExpectedJobError as exc:
            raise Invalid(str(exc)) from exc
        except VdbUnavailable as exc:
            raise Unavailable(str(exc), path="/format") from exc
        content = result.path.read_bytes()
    return ExportFile(content, result.filename, result.media_type, result.report)


def export(body: ExportCreate, settings: Settings, jobs: JobManager) -> ExportFile | JobSnapshot:
    """Solve the scene, then write it: at once (the file) or as a job (its first snapshot).

    Raises :class:`Unavailable` (a format this server cannot write), :class:`Invalid` (over a
    limit, an invalid scene or grid, a failed write) or ``JobsFull`` (no room for a job).
    """
    _check_available(body.format)
    check_particle_count(body.scene, settings)
    solution = _solve(body.scene, settings)
    spec = get_format(body.format)
    grid = _grid(body, solution) if spec.kind == "grid" else None
    if grid is None or int(np.prod(grid.resolution)) <= JOB_THRESHOLD_VOXELS:
        return _write_now(body, solution, grid)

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

    return jobs.submit(f"export-{spec.name}", work)
