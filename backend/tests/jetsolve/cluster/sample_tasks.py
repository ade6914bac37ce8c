"""Scenes for the sampled-sequence tests, and a sampling task that kills its worker on one frame.

The task is importable (not defined in a test module) because Dask pickles it by reference and
the worker processes import this module to run it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from jetsolve.cluster.sample_frames import SampleFrames

__all__ = ["KillsItsWorkerOnAFrame", "turning_wind"]


def turning_wind(path: Path, dim: int = 2) -> Path:
    """A scene whose one wide 0-jet turns from +x to +y between keys at t = 0 and t = 1."""

    def key(time, momentum):
        state = {"id": "w", "position": [0] * dim, "momentum": momentum, "sigma": 100.0}
        return {"time": time, "particles": [state]}

    x, y = ([1.0, 0.0, 0.5][:dim], [0.0, 1.0, 0.5][:dim])
    doc = {
        "schemaVersion": 1,
        "dim": dim,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1] * dim, "max": [1] * dim},
        "particles": [
            {"id": "w", "position": [0] * dim, "sigma": 100.0, "order": 0, "momentum": x}
        ],
        "elements": [],
        "timeline": {"interpolation": "linear", "keys": [key(0.0, x), key(1.0, y)]},
    }
    path.write_text(json.dumps(doc))
    return path


@dataclass(frozen=True)
class KillsItsWorkerOnAFrame(SampleFrames):
    """SampleFrames whose worker process exits abruptly at frame ``victim``, the first time
    only (leaving ``marker``)."""

    victim: int = 0
    marker: str = ""

    def run(self, source, target, previous, frame=None):
        if frame == self.victim and not Path(self.marker).exists():
            Path(self.marker).write_text(str(os.getpid()))
            os._exit(1)
        return super().run(source, target, previous, frame=frame)
