"""Projections: fit free jet particles to a velocity field, as a background job.

The field is either one in the field cache (imported before) or a field file given whole. A
``ratio`` fits the lattice, order and sigma whose .jetz file is R:1 against the raw float32
samples (``jetsolve.project_to_ratio``); otherwise the options say what to fit. The job's
result is the scene of the fitted particles as the .jetz file holds them (``.jetfield.json``,
built from that file); its report is the projection report (real bytes, the comparison at
equal bytes, the verdict) plus what the editor draws: the sigma sweep (``sweep``), the error
slice (``errorSlice``, an 8-bit image like the previews of imported fields; a 3D field's
middle z slice), for a 3D field the whole error volume (``errorVolume``, 8-bit, block maxima
past ``error_volume.MAX_SIDE`` samples a side: the editor slices it on any axis) and the .jetz
file itself (``jetz``: name, bytes and base64 content, for the download).
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Callable

import numpy as np

from app.core.errors import Invalid
from app.field_cache import FieldCache
from app.jobs import ExpectedJobError, JobContext, JobManager, JobResult, JobSnapshot
from app.services.error_volume import compact_error_volume
from app.services.fields import check_upload_size, image_public, parse_field
from jetsolve import (
    JETZ_MEDIA_TYPE,
    GridField,
    ProjectionOptions,
    ProjectionResult,
    project,
    project_to_ratio,
    raw_bytes,
    read_jetz,
    scalar_image,
    scene_from_jetz,
)

#: The name of the .jetz file of a projection (the report's ``jetz.filename``).
JETZ_FILENAME = "projection.jetz"


def options(**kwargs) -> ProjectionOptions:
    """The fit's options; :class:`Invalid` for a combination jetsolve refuses."""
    try:
        return ProjectionOptions(**kwargs)
    except ValueError as exc:
        raise Invalid(str(exc)) from exc


def json_safe(value):
    """``value`` with NaN and infinities as None.

    JSON has neither, and a CG fit reports a NaN condition number.
    """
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
    """The projection report, the sigma sweep, the error slice and the baseline's divergence.

    The error slice of a 3D field is its middle z slice; ``errorVolume`` (3D only) holds every
    slice.
    """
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
            "converged": r.converged,
            "iterations": r.iterations,
        }
        for r in result.sweep
    ]
    jetz = {
        "filename": JETZ_FILENAME,
        "mediaType": JETZ_MEDIA_TYPE,
        "bytes": len(result.jetz),
        "base64": base64.b64encode(result.jetz).decode("ascii"),
    }
    volume = {}
    if data.dim == 3:
        volume["errorVolume"] = compact_error_volume(result.error_volume, lo, hi)
    return json_safe(
        {
            **result.report,
            "sweep": sweep,
            "errorSlice": error_slice,
            **volume,
            "field": {"resolution": list(data.grid.resolution)},
            "jetz": jetz,
        }
    )


def scene_of(result: ProjectionResult) -> dict:
    """The scene of the particles as the .jetz file holds them, the report's headline in its
    meta (``projection``)."""
    doc = scene_from_jetz(read_jetz(result.jetz), JETZ_FILENAME)
    r = result.report
    doc["meta"]["projection"] = {k: r[k] for k in ("relativeL2", "particles", "sigma", "layout")}
    return doc


def _source(
    cache: FieldCache, body: bytes, field_id: str | None, format: str | None
) -> Callable[[], GridField]:
    """How the job gets its field: read from the cache now, or parsed from ``body`` in the job."""
    check_upload_size(body)
    if field_id is not None:
        if body:
            raise Invalid(
                "give either field (an imported field's id) or a file as the body, not both",
                path="/field",
            )
        data = cache.get(field_id).load()
        return lambda: data
    if not body:
        raise Invalid("the request body must be the field file; it is empty (or give field=<id>)")
    if format is None:
        raise Invalid("format is required with a field file as the body", path="/format")
    return lambda: parse_field(body, format).data  # parsed in the job: a big file takes a while


def fewest_ratio_particles(resolution, ratio: float, orders: tuple, precision: str) -> int:
    """About the fewest particles a ratio fit of a grid of ``resolution`` stores: its byte
    budget over the largest particle of ``orders``, before deflate (which stores more)."""
    d = len(resolution)
    numbers = max(d + (d * d - 1 if order == 1 else 0) for order in orders)
    return int(raw_bytes(resolution, d) / ratio // (numbers * np.dtype(precision).itemsize))


def check_ratio_scene(resolution, ratio: float, orders: tuple, precision: str, most: int):
    """:class:`Invalid` at ``/ratio`` when the fit's particles would not fit in a scene."""
    fewest = fewest_ratio_particles(resolution, ratio, orders, precision)
    if fewest > most:
        raise Invalid(
            f"ratio {ratio:g} keeps about {fewest:,} particles of this field, more than a scene "
            f"holds ({most:,}): ask for a ratio of at least {ratio * fewest / most:.3g}",
            path="/ratio",
        )


def start(
    jobs: JobManager,
    cache: FieldCache,
    fit: ProjectionOptions,
    body: bytes,
    *,
    field_id: str | None = None,
    format: str | None = None,
    ratio: float | None = None,
    orders: tuple = (0, 1),
    max_particles: int | None = None,
) -> JobSnapshot:
    """Start fitting a cached field (``field_id``, empty ``body``) or the file in ``body``.

    With ``ratio`` the fit is chosen for the bytes (``fit``'s particles and spacing are not
    used; its order only when ``orders`` names one). ``max_particles`` is the most the
    result's scene may hold: a ratio fit that would keep more is refused (a cached field's
    before the job starts, an uploaded one's in the job).

    Raises :class:`TooLarge` or :class:`Invalid` for the upload, ``FieldNotFound`` for an id
    no longer cached, ``JobsFull`` when no job can start.
    """
    if ratio is not None and not (isinstance(ratio, int | float) and math.isfinite(ratio)):
        raise Invalid(f"ratio must be a number, got {ratio!r}", path="/ratio")
    if ratio is not None and not ratio > 1:
        raise Invalid(f"ratio must be > 1, got {ratio:g}", path="/ratio")
    load = _source(cache, body, field_id, format)

    def check_scene(grid: GridField) -> None:
        if ratio is not None and max_particles is not None:
            check_ratio_scene(grid.grid.resolution, ratio, orders, fit.precision, max_particles)

    if field_id is not None:  # read already: refused before a job starts
        check_scene(load())

    def work(ctx: JobContext) -> JobResult:
        try:
            grid = load()
            if field_id is None:  # an upload, parsed just now
                check_scene(grid)
            if ratio is None:
                result = project(grid, fit, progress=ctx.progress, should_stop=ctx.should_stop)
            else:
                result = project_to_ratio(
                    grid,
                    float(ratio),
                    fit,
                    orders=orders,
                    progress=ctx.progress,
                    should_stop=ctx.should_stop,
                ).result
        except (ValueError, Invalid) as exc:
            raise ExpectedJobError(str(exc)) from exc
        kept = int(result.report["particles"])
        if max_particles is not None and kept > max_particles:
            raise ExpectedJobError(
                f"the fit keeps {kept:,} particles, more than a scene holds ({max_particles:,}): "
                "ask for a larger ratio"
            )
        out = ctx.workdir / "projection.jetfield.json"
        out.write_text(json.dumps(scene_of(result)))
        return JobResult(out, out.name, "application/json", job_report(result, grid))

    return jobs.submit("projection", work)
