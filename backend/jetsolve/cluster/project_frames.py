"""The per-frame task of ``jetsolve project`` over a sequence: fit particles, write ``.jetz``.

Each frame is read (``formats.registry.read_field``), checked against the first readable
frame's grid (a sequence shares one grid: another one is that frame's failure), fitted
(``fit.projection.project``) and written as ``<input stem>.jetz`` with its fit headline in the
file's metadata. A frame after another in its chain starts from that frame's particles, read
back from its ``.jetz``: with the same layout its sigma is reused (no sweep) and the solver
iterates from the previous momenta, which a slowly moving field keeps close.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.fit.field_summary import cell_grid_field
from jetsolve.fit.projection import project
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.formats.jetz import JETZ_VERSION, JetzParticles, read_jetz, write_jetz
from jetsolve.formats.registry import read_field

__all__ = ["GridReference", "ProjectFrames", "particles_for_ratio"]


def particles_for_ratio(resolution, ratio: float, order: int) -> int:
    """Particles whose float32 storage is the grid's float32 samples / ``ratio``.

    The measure of the projection report's ``compressionRatio``: a particle stores its
    position, momentum and sigma (and mu for 1-jets), a sample its d components.
    """
    if not ratio > 0:
        raise ValueError(f"--ratio must be > 0, got {ratio}")
    d = len(resolution)
    per_particle = 2 * d + 1 + (d * d if order == 1 else 0)
    return max(1, int(round(int(np.prod(resolution)) * d / (ratio * per_particle))))


@dataclass(frozen=True)
class GridReference:
    """The grid every frame must have: the first readable frame's."""

    source: str
    resolution: tuple
    bounds_min: tuple
    bounds_max: tuple

    @classmethod
    def of(cls, source: Path, data: GridField) -> GridReference:
        g = data.grid
        return cls(
            Path(source).name,
            tuple(int(n) for n in g.resolution),
            tuple(float(x) for x in g.bounds_min),
            tuple(float(x) for x in g.bounds_max),
        )

    def check(self, source: Path, data: GridField) -> None:
        other = GridReference.of(source, data)
        same = (
            other.resolution == self.resolution
            and np.allclose(other.bounds_min, self.bounds_min, rtol=1e-9)
            and np.allclose(other.bounds_max, self.bounds_max, rtol=1e-9)
        )
        if not same:
            raise ValueError(
                f"grid {_describe(other)} differs from {_describe(self)} of the first frame "
                f"({self.source}): every frame of a sequence needs the same grid"
            )


def _describe(ref: GridReference) -> str:
    res = "x".join(map(str, ref.resolution))
    return f"{res} over {list(ref.bounds_min)}..{list(ref.bounds_max)}"


@dataclass(frozen=True)
class ProjectFrames:
    """Project every frame with ``options`` (ProjectionOptions' fields).

    ``ratio`` (the report's compression ratio) sets the particle count and ``spacing_voxels``
    the spacing in voxels of the frames, both from the first frame's grid; ``precision`` is the
    .jetz storage (float32 or float16).
    """

    kind: ClassVar[str] = "project"

    options: dict = dataclasses.field(default_factory=dict)
    ratio: float | None = None
    spacing_voxels: float | None = None
    precision: str = "float32"
    reference: GridReference | None = None

    def __post_init__(self):
        ProjectionOptions(**self.options)  # refuse bad options before any frame runs
        if self.ratio is not None and not self.ratio > 0:
            raise ValueError(f"--ratio must be > 0, got {self.ratio}")
        if self.ratio is not None and self.options.get("particles") is not None:
            raise ValueError("give --ratio or --particles, not both")

    def fingerprint(self) -> dict:
        return {
            "projection": dict(sorted(self.options.items())),
            "ratio": self.ratio,
            "spacingVoxels": self.spacing_voxels,
            "precision": self.precision,
            "jetzVersion": JETZ_VERSION,
        }

    def output_name(self, source: Path) -> str:
        return Path(source).stem + ".jetz"

    def prepare(self, sources: Sequence[Path]) -> ProjectFrames:
        """This task with the grid of the first frame that reads (None if none does)."""
        for source in sources:
            try:
                data = cell_grid_field(read_field(source))
            except Exception:  # that frame reports its own error when it runs
                continue
            return dataclasses.replace(self, reference=GridReference.of(source, data))
        return self

    def projection_options(self, data: GridField) -> ProjectionOptions:
        values = dict(self.options)
        if self.ratio is not None:
            values["particles"] = particles_for_ratio(
                data.grid.resolution, self.ratio, values.get("order", 0)
            )
        if self.spacing_voxels is not None:
            values["spacing"] = self.spacing_voxels * float(np.mean(data.grid.spacing))
        return ProjectionOptions(**values)

    def run(self, source: Path, target: Path, previous) -> dict:
        data = cell_grid_field(read_field(source))
        reference = self.reference or GridReference.of(source, data)
        reference.check(source, data)
        options = self.projection_options(data)
        result = refused = None
        if previous is not None:
            try:
                result = project(data, options, warm_start=previous)
            except ValueError as exc:  # e.g. another layout: fit this frame from scratch
                refused = str(exc)
        if result is None:
            result = project(data, options)
        r = result.report
        headline = {k: r[k] for k in ("relativeL2", "particles", "sigma", "layout")}
        metadata = {
            "source": Path(source).name,
            "bounds": {
                "min": data.grid.bounds_min.tolist(),
                "max": data.grid.bounds_max.tolist(),
            },
            "projection": headline,
        }
        particles = JetzParticles.from_field(result.fit.field, metadata=metadata)
        written = write_jetz(target, particles, precision=self.precision)
        metrics = {
            **headline,
            "baselineRelativeL2": r["baseline"]["relativeL2"],
            "max": r["max"],
            "compressionRatio": r["compressionRatio"],
            "fileRatio": r["bytes"]["gridFloat32"] / written.nbytes,
            "method": r["method"],
            "iterations": r["iterations"],
            "converged": r["converged"],
            "fitSeconds": r["seconds"],
            "warmStart": r["warmStart"],
        }
        if refused is not None:
            metrics["warmStartRefused"] = refused
        return metrics

    def load(self, output: Path) -> JetField:
        """The particles of a written frame: the next frame's warm start."""
        return JetField(*read_jetz(output).field_arrays())
