"""Deformations of imported frames by a scene's flow: the whole frame as a job, one slice at once.

The frame is one kept by ``/api/fields`` (velocity and/or scalars such as density). The job
runs ``jetsolve.deform_frame`` and writes the deformed frame in the upload's format (NPZ for
FGA and VF uploads, or the one asked); its report is the deform report (mass change, det Q,
largest displacement, divergence in and out, the grid method's check). The preview deforms one
scalar on a plane of pixels (``jetsolve.deformed_slice``) and keeps the scalar's spline of the
last few frames, so an edit only redoes the flow.
"""

from __future__ import annotations

import base64
import re
import threading
from collections import OrderedDict

import numpy as np

from app.core.errors import Invalid, NotFound, Unavailable
from app.core.settings import Settings
from app.field_cache import CachedField, FieldCache, FieldNotFound
from app.jobs import ExpectedJobError, JobContext, JobManager, JobResult, JobSnapshot
from app.models.deformations import (
    MAX_PREVIEW_SIDE,
    DeformationCreate,
    DeformationPreviewCreate,
    DeformationPreviewPublic,
)
from app.services.dynamics import solve_for_motion
from app.services.projections import json_safe
from jetsolve import (
    FORMATS,
    DeformReport,
    Frame,
    SteadyField,
    deform_frame,
    deformed_slice,
    scalar_spline,
    vdb_status,
    write_frame,
)

AXES = ("x", "y", "z")
#: Formats a deformed frame is written in.
FRAME_FORMATS = ("npz", "vti", "vdb")
#: Default largest side of a preview image (the frame's own grid when smaller).
PREVIEW_SIDE = 256
#: Scalar splines kept for previews (by field id and scalar name).
SPLINES_KEPT = 4

_splines: OrderedDict = OrderedDict()
_splines_lock = threading.Lock()


def _entry(cache: FieldCache, field_id: str) -> CachedField:
    try:
        return cache.get(field_id)
    except FieldNotFound as exc:
        raise NotFound(str(exc), path="/field") from None


def _solved_field(scene: dict, settings: Settings, dim: int):
    solution = solve_for_motion(scene, settings)
    if solution.field.dim != dim:
        raise Invalid(f"the scene is {solution.field.dim}D but the field is {dim}D", path="/field")
    return SteadyField(solution.field)


def _output_format(asked: str | None, entry: CachedField, dim: int) -> str:
    fmt = asked or (entry.format if entry.format in FRAME_FORMATS else "npz")
    if fmt == "vdb":
        if dim != 3:
            raise Invalid("VDB frames are 3D; this field is 2D (write npz or vti)", path="/format")
        vdb = vdb_status()
        if not vdb.available:
            raise Unavailable(f"VDB files cannot be written here: {vdb.reason}", path="/format")
    return fmt


def _filename(entry: CachedField, fmt: str) -> str:
    stem = re.sub(r"\.[A-Za-z0-9]+$", "", entry.name)
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", stem).strip("._") or "frame"
    return f"{stem[:80]}-deformed.{fmt}"


def job_report(report: DeformReport, entry: CachedField, frame: Frame, fmt: str, name: str):
    """The deform report as the API gives it (camelCase), with the field and the file."""
    out = report.to_dict()
    out["field"] = {
        "id": entry.id,
        "resolution": [int(n) for n in frame.resolution],
        "scalars": list(frame.scalars),
    }
    out["format"], out["filename"] = fmt, name
    return json_safe(out)


def start(
    body: DeformationCreate, settings: Settings, jobs: JobManager, cache: FieldCache
) -> JobSnapshot:
    """Check the field, scene and format now (4xx naming the member), then start the job."""
    entry = _entry(cache, body.field)
    dim = len(entry.summary.resolution)
    field = _solved_field(body.scene, settings, dim)
    fmt = _output_format(body.format, entry, dim)
    frame = entry.load_frame()  # read now: the cache may drop it before the job runs
    name = _filename(entry, fmt)

    def work(ctx: JobContext) -> JobResult:
        try:
            edited, report = deform_frame(
                field,
                frame,
                body.time,
                body.steps,
                method=body.method,
                should_stop=ctx.should_stop,
                progress=lambda f: ctx.progress(0.95 * f),
            )
            path = ctx.workdir / name
            write_frame(path, edited)
        except ValueError as exc:
            raise ExpectedJobError(str(exc)) from exc
        media = FORMATS[fmt].media_type
        return JobResult(path, name, media, job_report(report, entry, frame, fmt, name))

    return jobs.submit("deformation", work)


def _scalar_name(body: DeformationPreviewCreate, entry: CachedField) -> str:
    names = [n for n, _, _ in entry.scalars]
    if not names:
        raise Invalid(
            f"field {entry.id!r} holds no scalar (density, ...) to show: import a frame with one",
            path="/scalar",
        )
    if body.scalar is None:
        return "density" if "density" in names else names[0]
    if body.scalar not in names:
        raise Invalid(
            f"field {entry.id!r} has no scalar {body.scalar!r} (it has {', '.join(names)})",
            path="/scalar",
        )
    return body.scalar


def _slice_of(body: DeformationPreviewCreate, entry: CachedField) -> tuple[int, int | None]:
    shape = tuple(entry.summary.resolution)
    if len(shape) == 2:
        if body.axis is not None:
            raise Invalid("a 2D field is one image: it takes no axis", path="/axis")
        if body.index is not None:
            raise Invalid("a 2D field is one image: it takes no index", path="/index")
        return 2, None
    axis = AXES.index(body.axis or "z")
    if body.index is not None and body.index >= shape[axis]:
        raise Invalid(
            f"index must be < {shape[axis]} (the cells along {AXES[axis]}), got {body.index}",
            path="/index",
        )
    return axis, body.index


def _resolution(body: DeformationPreviewCreate, entry: CachedField, axis: int) -> tuple:
    shape = tuple(entry.summary.resolution)
    in_plane = [n for k, n in enumerate(shape) if k != axis]
    if body.resolution is None:
        return tuple(min(int(n), PREVIEW_SIDE) for n in in_plane)
    for k, n in enumerate(body.resolution):
        if not 2 <= n <= MAX_PREVIEW_SIDE:
            raise Invalid(
                f"each side must be 2..{MAX_PREVIEW_SIDE} pixels, got {n}", path=f"/resolution/{k}"
            )
    return tuple(body.resolution)


def _spline(entry: CachedField, frame: Frame, scalar: str):
    key = (entry.id, scalar)
    with _splines_lock:
        if key in _splines:
            _splines.move_to_end(key)
            return _splines[key]
    spline = scalar_spline(frame, scalar)
    with _splines_lock:
        _splines[key] = spline
        while len(_splines) > SPLINES_KEPT:
            _splines.popitem(last=False)
    return spline


def preview(
    body: DeformationPreviewCreate, settings: Settings, cache: FieldCache
) -> DeformationPreviewPublic:
    """One scalar of the frame deformed on a plane of pixels (4xx naming the member)."""
    entry = _entry(cache, body.field)
    dim = len(entry.summary.resolution)
    scalar = _scalar_name(body, entry)
    axis, index = _slice_of(body, entry)
    width, height = _resolution(body, entry, axis)
    field = _solved_field(body.scene, settings, dim)
    frame = entry.load_frame(with_velocity=False)
    spline = _spline(entry, frame, scalar)
    try:
        s = deformed_slice(
            field,
            frame,
            scalar,
            body.time,
            body.steps,
            (width, height),
            axis if dim == 3 else None,
            index,
            spline=spline,
        )
    except ValueError as exc:
        raise Invalid(str(exc)) from exc
    pixels = np.ascontiguousarray(s.values.T, dtype="<f4")  # rows of constant v
    return DeformationPreviewPublic(
        scalar=scalar,
        width=width,
        height=height,
        axis=AXES[s.axis],
        index=s.index,
        coordinate=s.coordinate,
        u_axis=AXES[s.u_axis],
        v_axis=AXES[s.v_axis],
        u_range=list(s.u_range),
        v_range=list(s.v_range),
        min=float(pixels.min()),
        max=float(pixels.max()),
        values=base64.b64encode(pixels.tobytes()).decode("ascii"),
        time=float(body.time),
        steps=int(body.steps),
        max_displacement=s.max_displacement,
    )
