"""Sequence exports: a frame range of a moving field, as a background job with progress and cancel.

The motion is the scene's timeline (its keyframes; a scene without them stays still) or the
Hamiltonian dynamics of its solved particles. The job writes ``name_0001.ext`` ... through
``jetsolve.export_sequence`` and hands back one zip of them, or samples every frame into one NPZ
whose ``velocity`` has the time axis first (``packaging: "stack"``).
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import numpy as np

from app.core.errors import Invalid, Unavailable
from app.core.settings import Settings
from app.jobs import ExpectedJobError, JobContext, JobManager, JobResult, JobSnapshot
from app.models.dynamics import SequenceCreate
from app.services.dynamics import MAX_PAIR_STEPS, solve_for_motion, state_of
from app.services.exports import sample_grid
from jetsolve import (
    Cancelled,
    Keyframe,
    SceneSolution,
    Timeline,
    VdbUnavailable,
    export_sequence,
    get_format,
    sample_velocity,
    simulate,
    static_timeline,
    timeline_of,
)

#: Most voxels of all the frames of one sequence together.
MAX_SEQUENCE_VOXELS = 128**3 * 120
#: Most voxels of a stacked NPZ (held in memory, float32): 384 MiB in 3D.
MAX_STACK_VOXELS = 2**25


def _frames(body: SequenceCreate, voxels: int) -> range:
    if body.last < body.first:
        raise Invalid(
            f"the last frame {body.last} comes before the first {body.first}", path="/last"
        )
    frames = range(body.first, body.last + 1)
    if len(frames) > 1000:
        raise Invalid(f"at most 1000 frames, got {len(frames)}", path="/last")
    limit = MAX_STACK_VOXELS if body.packaging == "stack" else MAX_SEQUENCE_VOXELS
    if voxels * len(frames) > limit:
        raise Invalid(
            f"{len(frames)} frames of {voxels} voxels is more than {limit} voxels in all "
            f"({body.packaging}); use fewer frames or a coarser resolution",
            path="/resolution",
        )
    return frames


def _simulation(body: SequenceCreate, solution: SceneSolution, count: int):
    """The state to move and its steps, checked before the job starts."""
    state = state_of(solution)
    steps = max(1, (count - 1) * body.steps_per_frame)
    if state.n * state.n * steps > MAX_PAIR_STEPS:
        raise Invalid(
            f"{state.n} particles over {steps} steps is too much work (particles^2 x steps at "
            f"most {MAX_PAIR_STEPS:g}): fewer frames or steps per frame",
            path="/stepsPerFrame",
        )
    return state, steps


def _simulated(body: SequenceCreate, state, steps: int, count: int, ctx) -> Timeline:
    """Run the dynamics inside the job (cancellable), every ``stepsPerFrame``-th step a key."""
    try:
        run = simulate(
            state, max(count - 1, 1) / body.fps, steps, blend=body.blend,
            progress=ctx.progress, should_stop=ctx.should_stop,
        )  # fmt: skip
    except ValueError as exc:
        raise ExpectedJobError(str(exc)) from exc
    ids = tuple(f"p{i}" for i in range(state.n))
    sigma = np.full(state.n, state.sigma)
    keys = [Keyframe(float(run.t[k]), ids, run.q[k], run.p[k], run.mu[k], sigma)
            for k in range(0, steps + 1, body.steps_per_frame)]  # fmt: skip
    return Timeline(keys, "linear")


class _Share:
    """A job context whose progress fills [start, start + size] of the job's."""

    def __init__(self, ctx: JobContext, start: float, size: float):
        self.workdir, self.should_stop = ctx.workdir, ctx.should_stop
        self._ctx, self._start, self._size = ctx, start, size

    def progress(self, fraction: float) -> None:
        self._ctx.progress(self._start + self._size * fraction)


def _slug(scene: dict) -> str:
    name = scene.get("name") if isinstance(scene.get("name"), str) else ""
    return re.sub(r"[^A-Za-z0-9_-]+", "-", name).strip("-")[:60] or "field"


def _stack(body, timeline, grid, frames, a, ctx) -> tuple[Path, dict]:
    velocity, times = [], []
    for k, _ in enumerate(frames):
        if ctx.should_stop():
            raise Cancelled("the sequence export was cancelled")
        t = timeline.start + k / body.fps
        field = timeline.field_at(t, a=a)
        velocity.append(
            sample_velocity(field, grid, should_stop=ctx.should_stop).astype(np.float32)
        )
        times.append(t)
        ctx.progress((k + 1) / len(frames))
    path = ctx.workdir / f"{_slug(body.scene)}-sequence.npz"
    with path.open("wb") as out:
        np.savez(
            out,
            velocity=np.stack(velocity),
            times=np.array(times),
            frames=np.array(list(frames)),
            bounds_min=np.asarray(grid.bounds_min, float),
            bounds_max=np.asarray(grid.bounds_max, float),
            sampling=np.array("cell"),
            format_version=np.array(1),
        )
    return path, {"frames": len(frames), "fps": body.fps, "times": times}


def _zip(body, timeline, grid, frames, a, ctx) -> tuple[Path, dict]:
    folder = ctx.workdir / "frames"
    folder.mkdir()
    ext = get_format(body.format).extension
    try:
        report = export_sequence(
            timeline, grid, str(folder / f"{_slug(body.scene)}_####{ext}"), frames, body.fps,
            a=a, format=body.format, preset=body.preset,
            progress=lambda f: ctx.progress(0.98 * f), should_stop=ctx.should_stop,
        )  # fmt: skip
    except (VdbUnavailable, ValueError) as exc:
        raise ExpectedJobError(str(exc)) from exc
    path = ctx.workdir / f"{_slug(body.scene)}-sequence.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:
        for name in report.files:
            archive.write(name, Path(name).name)
    return path, {**report.to_dict(), "files": [Path(f).name for f in report.files]}


def export_sequence_job(body: SequenceCreate, settings: Settings, jobs: JobManager) -> JobSnapshot:
    """Check everything, then start the job; its first snapshot."""
    spec = get_format(body.format)
    available, reason = spec.status()
    if not available:
        raise Unavailable(f"{body.format} export is unavailable: {reason}", path="/format")
    if body.packaging == "stack" and (body.format != "npz" or body.preset != "identity"):
        raise Invalid("a stacked sequence is one NPZ in our axes: format npz, preset identity",
                      path="/packaging")  # fmt: skip
    solution = solve_for_motion(body.scene, settings)
    grid = sample_grid(body.resolution, body.bounds, solution, per=" a frame")
    frames = _frames(body, int(np.prod(grid.resolution)))
    if spec.needs_3d and solution.scene.dim != 3:
        raise Invalid(f"{body.format} holds 3D fields; this scene is 2D", path="/format")
    if spec.max_size is not None and max(grid.resolution) > spec.max_size:
        raise Invalid(f"{body.format} takes at most {spec.max_size} per axis", path="/resolution")
    simulation = _simulation(body, solution, len(frames)) if body.motion == "dynamics" else None
    keyed = timeline_of(solution.scene)
    still = keyed if keyed is not None else static_timeline(solution.field)
    a = solution.field.a
    write = _stack if body.packaging == "stack" else _zip

    def work(ctx: JobContext) -> JobResult:
        timeline, share = still, ctx
        if simulation is not None:  # the run is a fifth of the job's progress
            timeline = _simulated(body, *simulation, len(frames), _Share(ctx, 0.0, 0.2))
            share = _Share(ctx, 0.2, 0.8)
        path, report = write(body, timeline, grid, frames, a, share)
        report.update(motion=body.motion, packaging=body.packaging, bytes=path.stat().st_size)
        media = "application/zip" if path.suffix == ".zip" else "application/octet-stream"
        return JobResult(path, path.name, media, report)

    return jobs.submit(f"sequence-{body.format}", work)
