"""The per-frame task of ``jetsolve sample SCENE --frames A-B`` on the cluster: u(x, t_k) out.

Frame k of ``--frames A-B`` at ``fps`` is the field at ``frame_time`` (the timeline's start
plus (k - A) / fps) of the motion in the scene file (``export.sequence.moving_field``: its
keyframes, the still scene, or a simulated trajectory), sampled on the export grid and written by
``export.sequence.export_frame``, as the local ``sample --frames`` does. The motion is read
(and the scene solved) once per worker process, again only when the file's bytes change.
Every frame's input is the scene file, so a frame is up to date while the file's bytes and
the options (first frame, fps, grid, format, export options) are unchanged.

VDB frames are written through a long-lived :class:`~jetsolve.formats.vdb.VdbWriter`: one per
worker thread (one per worker process on the LocalCluster, whose workers have one thread),
started at the thread's first VDB frame and reused by its later ones; a writer found dead is
replaced (and the frame written through the new one). Frames are independent: there is
nothing to warm-start.
"""

from __future__ import annotations

import atexit
import contextvars
import dataclasses
import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from jetsolve.cluster.manifest import file_sha256, latest_only
from jetsolve.export.sequence import export_frame, frame_paths, frame_time, moving_field
from jetsolve.field.sampling import GridSpec
from jetsolve.formats.vdb import VdbUnavailable, VdbWriter

__all__ = ["SampleFrames"]

_THREAD = threading.local()  # .writer, .context: this thread's VDB writer, entered in .context


@latest_only
def _moving(scene: str, sha: str, ridge: float):
    """The scene's motion (``sha``, the scene file's hash, is part of the key)."""
    return moving_field(scene, ridge)


def _with_vdb_writer(call):
    """``call()`` where ``write_vdb`` goes through this thread's long-lived writer.

    The writer is entered once, inside a context of its own that later frames run in (a Dask
    task runs in a fresh copy of its thread's context, so entering it in the task would not
    outlive the task). A writer that fails is closed; if an earlier frame had started it (it
    may have died since), the frame is tried once more with a new one.
    """
    while True:
        fresh = getattr(_THREAD, "context", None) is None
        if fresh:
            writer, context = VdbWriter(), contextvars.copy_context()
            context.run(writer.__enter__)
            atexit.register(writer.close)
            _THREAD.writer, _THREAD.context = writer, context
        try:
            return _THREAD.context.run(call)
        except VdbUnavailable:
            _THREAD.writer.close()
            _THREAD.context = None
            if fresh:
                raise


@dataclass(frozen=True)
class SampleFrames:
    """Sample frames ``first``.. of the motion in ``scene`` at ``fps`` on the grid
    ``resolution`` over ``bounds_min``..``bounds_max``, each written to the frame's name in
    ``pattern`` (one run of ``#``); ``options``: ``export_field``'s (format, preset, ...)."""

    kind: ClassVar[str] = "sample"

    scene: str
    pattern: str
    first: int
    fps: float
    resolution: tuple
    bounds_min: tuple
    bounds_max: tuple
    options: dict = dataclasses.field(default_factory=dict)
    ridge: float = 0.0
    scene_sha256: str = dataclasses.field(default="", compare=False)

    def __post_init__(self):
        GridSpec(self.resolution, self.bounds_min, self.bounds_max)  # refuse a bad grid early
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise ValueError(f"--fps must be a positive number, got {self.fps}")
        frame_paths(self.pattern, range(self.first, self.first + 1))  # one run of #
        object.__setattr__(self, "scene", str(Path(self.scene).resolve()))
        object.__setattr__(self, "scene_sha256", file_sha256(self.scene))

    def fingerprint(self) -> dict:
        return {
            "first": int(self.first),
            "fps": float(self.fps),
            "resolution": [int(n) for n in self.resolution],
            "boundsMin": [float(x) for x in self.bounds_min],
            "boundsMax": [float(x) for x in self.bounds_max],
            "ridge": float(self.ridge),
            "export": {k: list(v) if isinstance(v, tuple) else v for k, v in self.options.items()},
        }

    def output_name(self, source: Path, frame: int) -> str:
        return frame_paths(self.pattern, range(frame, frame + 1))[0].name

    def prepare(self, sources: Sequence[Path]) -> SampleFrames:
        return self

    def time_of(self, timeline, frame: int) -> float:
        return frame_time(timeline, self.first, frame, self.fps)

    def run(self, source: Path, target: Path, previous, frame: int | None = None) -> dict:
        if frame is None:
            raise ValueError("a sampled sequence runs numbered frames (run_frames(frames=...))")
        moving = _moving(self.scene, self.scene_sha256, self.ridge)
        t = self.time_of(moving.timeline, frame)
        grid = GridSpec(self.resolution, self.bounds_min, self.bounds_max)

        def export():
            return export_frame(moving.timeline, grid, target, t, a=moving.a, **self.options)

        vdb = self.options.get("format") == "vdb"
        report = _with_vdb_writer(export) if vdb else export()
        metrics = {
            "frame": int(frame),
            "time": t,
            "format": report.format,
            "maxSpeed": report.max_speed,
            "fdMaxAbsDiv": report.fd_max_abs_div,
            "warnings": list(report.warnings),
        }
        if vdb:
            metrics["vdbWriterPid"] = _THREAD.writer.pid
        return metrics

    def load(self, output: Path):
        return None
