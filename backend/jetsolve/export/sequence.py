"""Frame sequences of a field that moves: one file per frame, named by a ``#`` pattern.

``out_####.vdb`` with frames 1-120 writes out_0001.vdb ... out_0120.vdb; frame f is the field at
time (f - first) / fps (``frame_time``), from a :class:`~jetsolve.timeline.keyframes.Timeline`
(``moving_field``: a scene's keys, a still scene, or a simulated trajectory). Each frame is
written by :func:`~jetsolve.export.fields.export_field` (sampling, host axes, atomic write);
progress counts frames, and a cancel stops between (and within) frames. VDB frames all go
through one :class:`~jetsolve.formats.vdb.VdbWriter`, so the OpenVDB interpreter starts once
per sequence rather than once per file. ``export_frame`` is one frame of it, for callers that
write the frames elsewhere (``cluster.sample_frames``).
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jetsolve.export.fields import export_field
from jetsolve.field.sampling import GridSpec
from jetsolve.fit.jetz_io import scene_from_jetz
from jetsolve.formats.jetz import read_jetz
from jetsolve.formats.registry import format_for_path, get_format
from jetsolve.formats.vdb import VdbWriter, active_writer
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene
from jetsolve.scene.timeline import timeline_of
from jetsolve.timeline.keyframes import Keyframe, Timeline

__all__ = [
    "MovingField",
    "SequenceReport",
    "export_frame",
    "export_sequence",
    "frame_paths",
    "frame_time",
    "moving_field",
    "parse_frames",
    "report_path_of",
    "solve_scene_file",
    "static_timeline",
    "timeline_from_trajectory",
]

_HASHES = re.compile(r"#+")


def parse_frames(text: str) -> range:
    """``"1-120"`` -> frames 1..120; ``"7"`` -> frame 7."""
    match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", text)
    if not match:
        raise ValueError(f"--frames must be FIRST-LAST or one frame number, got {text!r}")
    first = int(match.group(1))
    last = int(match.group(2)) if match.group(2) is not None else first
    if last < first:
        raise ValueError(f"--frames {text}: the last frame comes before the first")
    return range(first, last + 1)


def frame_paths(pattern: str, frames: range) -> list[Path]:
    """The file of each frame: the pattern's one run of ``#`` replaced by the zero-padded number."""
    runs = _HASHES.findall(Path(pattern).name)
    if len(runs) != 1:
        raise ValueError(
            f"the output {pattern!r} needs exactly one run of # for the frame number "
            "(e.g. out_####.vdb)"
        )
    width = len(runs[0])
    if len(str(frames[-1])) > width:
        raise ValueError(f"frame {frames[-1]} has more digits than the {width} # of {pattern!r}")
    return [Path(_HASHES.sub(str(f).zfill(width), pattern)) for f in frames]


def report_path_of(pattern) -> Path:
    """Where a sampled sequence's run report goes: beside its frames, the pattern's run of #
    replaced by ``report`` (``out_####.vdb`` -> ``out_report.json``)."""
    path = Path(pattern)
    return path.with_name(_HASHES.sub("report", path.name, count=1)).with_suffix(".json")


@dataclass
class SequenceReport:
    frames: int
    fps: float
    times: list[float]
    files: list[str]

    def to_dict(self) -> dict:
        return {"frames": self.frames, "fps": self.fps, "times": self.times, "files": self.files}


def timeline_from_trajectory(path) -> Timeline:
    """A simulated trajectory (``jetsolve simulate``'s NPZ) as keys at every step, linearly
    interpolated between steps."""
    with np.load(Path(path), allow_pickle=False) as z:
        missing = [k for k in ("t", "q", "p", "mu", "sigma") if k not in z.files]
        if missing:
            raise ValueError(f"{path}: not a trajectory (no {', '.join(missing)})")
        t, q, p, mu, sigma = (z[k] for k in ("t", "q", "p", "mu", "sigma"))
    ids = tuple(f"p{i}" for i in range(q.shape[1]))
    keys = [Keyframe(float(t[k]), ids, q[k], p[k], mu[k], sigma) for k in range(len(t))]
    return Timeline(keys, "linear")


def solve_scene_file(path, ridge: float = 0.0):
    """The solved scene of a scene JSON file, or of a .jetz particle file (free particles)."""
    if Path(path).suffix.lower() == ".jetz":
        return solve_scene(scene_from_jetz(read_jetz(path), Path(path).name), ridge=ridge)
    return solve_scene(read_scene_file(path), ridge=ridge)


def static_timeline(field) -> Timeline:
    """A still field as a timeline of one key (every frame the same)."""
    mu = field.mu if field.mu is not None else np.zeros((field.n, field.dim, field.dim))
    ids = tuple(f"p{i}" for i in range(field.n))
    return Timeline([Keyframe(0.0, ids, field.positions, field.momenta, mu, field.sigma)])


@dataclass(frozen=True)
class MovingField:
    """What a sequence samples: the timeline, the kernel's ``a``, the dimension and the scene's
    box (None for a trajectory, which holds no box)."""

    timeline: Timeline
    a: float
    dim: int
    bounds_min: np.ndarray | None = None
    bounds_max: np.ndarray | None = None


def moving_field(path, ridge: float = 0.0) -> MovingField:
    """The motion in a file: a trajectory NPZ of ``jetsolve simulate``, or a scene (its
    keyframes; a scene without them stays still) solved with ``ridge``."""
    if Path(path).suffix.lower() == ".npz":
        timeline = timeline_from_trajectory(path)
        return MovingField(timeline, 1.0, int(timeline.keys[0].positions.shape[1]))
    solution = solve_scene_file(path, ridge)
    keyed = timeline_of(solution.scene)
    timeline = keyed if keyed is not None else static_timeline(solution.field)
    scene = solution.scene
    return MovingField(timeline, solution.field.a, scene.dim, scene.bounds_min, scene.bounds_max)


def frame_time(timeline: Timeline, first: int, frame: int, fps: float) -> float:
    """The time of ``frame`` in a sequence that starts at frame ``first`` (the timeline's
    start)."""
    return timeline.start + (frame - first) / fps


def export_frame(timeline: Timeline, grid: GridSpec, path, t: float, *, a: float = 1.0, **options):
    """The field at time ``t`` sampled on ``grid`` and written to ``path`` (``export_field``'s
    options); its export report."""
    return export_field(timeline.field_at(t, a=a), grid, path, **options)


def export_sequence(
    timeline: Timeline,
    grid: GridSpec,
    pattern: str,
    frames: range,
    fps: float,
    *,
    a: float = 1.0,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    **export_options,
) -> SequenceReport:
    """Write one file per frame of ``frames`` at ``fps`` frames per second."""
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"--fps must be a positive number, got {fps}")
    paths = frame_paths(pattern, frames)
    fmt = export_options.get("format")
    spec = get_format(fmt) if fmt is not None else format_for_path(paths[0])
    with _writer_for(spec.name):
        times = _export_frames(
            timeline, grid, paths, frames, fps, a, progress, should_stop, export_options
        )
    return SequenceReport(len(paths), float(fps), times, [str(p) for p in paths])


def _writer_for(fmt: str):
    """One VDB worker for the whole sequence (unless the caller has one open already)."""
    if fmt == "vdb" and active_writer() is None:
        return VdbWriter()
    return contextlib.nullcontext()


def _export_frames(timeline, grid, paths, frames, fps, a, progress, should_stop, options):
    times = []
    for index, (frame, path) in enumerate(zip(frames, paths, strict=True)):
        t = frame_time(timeline, frames[0], frame, fps)

        def frame_progress(fraction, index=index):
            if progress is not None:
                progress((index + fraction) / len(paths))

        export_frame(
            timeline,
            grid,
            path,
            t,
            a=a,
            progress=frame_progress,
            should_stop=should_stop,
            **options,
        )
        times.append(t)
    return times
