"""Small frame sequences for the cluster tests, and tasks that kill their worker on one frame.

The tasks are importable (not defined in a test module) because Dask pickles them by reference
and the worker processes import this module to run them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jetsolve.cluster.project_frames import ProjectFrames
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz

__all__ = ["KillsItsWorker", "moving_frames", "write_frame"]

N = 16


def write_frame(path: Path, shift: float, n: int = N) -> Path:
    """A 2D frame n x n over [0, 16]^2: eight 0-jets, moved by ``shift`` along x and y."""
    rng = np.random.default_rng(0)
    positions = rng.uniform(4, 12, (8, 2)) + shift
    field = JetField(positions, rng.normal(size=(8, 2)), None, 3.0)
    box = (np.zeros(2), np.full(2, float(N)))
    velocity = sample_velocity(field, GridSpec((n, n), *box), dtype=np.float32)
    write_npz(path, ExportGrid(velocity, *box))
    return path


def moving_frames(folder: Path, count: int) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    return [write_frame(folder / f"frame_{k:03d}.npz", 0.25 * k) for k in range(count)]


@dataclass(frozen=True)
class KillsItsWorker(ProjectFrames):
    """ProjectFrames whose worker process exits abruptly on the frame named ``victim``: the
    first time only (leaving ``marker``), or every time with ``always``."""

    victim: str = ""
    marker: str = ""
    always: bool = False

    def run(self, source, target, previous):
        if Path(source).name == self.victim and (self.always or not Path(self.marker).exists()):
            Path(self.marker).write_text(str(os.getpid()))
            os._exit(1)
        return super().run(source, target, previous)
