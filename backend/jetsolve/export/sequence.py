"""Frame sequences of a field that moves: one file per frame, named by a ``#`` pattern.

``out_####.vdb`` with frames 1-120 writes out_0001.vdb ... out_0120.vdb; frame f is the field at
time (f - first) / fps, from a :class:`~jetsolve.timeline.keyframes.Timeline` (keys or a
simulated trajectory). Each frame is written by :func:`~jetsolve.export.fields.export_field`
(sampling, host axes, atomic write); progress counts frames, and a cancel stops between (and
within) frames. VDB frames all go through one :class:`~jetsolve.formats.vdb.VdbWriter`, so the
OpenVDB interpreter starts once per sequence rather than once per file.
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
from jetsolve.formats.registry import format_for_path, get_format
from jetsolve.formats.vdb import VdbWriter, active_writer
from jetsolve.timeline.keyframes import Keyframe, Timeline

__all__ = [
    "SequenceReport",
    "export_sequence",
    "frame_paths",
    "parse_frames",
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
        t = timeline.start + (frame - frames[0]) / fps

        def frame_progress(fraction, index=index):
            if progress is not None:
                progress((index + fraction) / len(paths))

        export_field(
            timeline.field_at(t, a=a),
            grid,
            path,
            progress=frame_progress,
            should_stop=should_stop,
            **options,
        )
        times.append(t)
    return times
