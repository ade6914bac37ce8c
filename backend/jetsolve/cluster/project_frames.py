"""The per-frame task of ``jetsolve project`` over a sequence: fit particles, write ``.jetz``.

Each frame is read (``formats.registry.read_field``), checked against the first readable
frame's grid (a sequence shares one grid: another one is that frame's failure), fitted
(``fit.projection.project``) and written as ``<input stem>.jetz``, the bytes the fit's report
measures. With ``ratio`` a chain's first frame is a ratio fit (``fit.ratio_fit``: lattice,
order and sigma chosen so that the file is R:1 against the raw float32 samples, as
``jetsolve project FIELD --ratio R`` does); a frame after another in its chain starts from that
frame's particles, read back from its ``.jetz``: the same lattice, order and sigma (no sweep),
and the solver iterates from the previous momenta, which a slowly moving field keeps close.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, NamedTuple

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.fit.baselines import raw_bytes
from jetsolve.fit.field_summary import cell_grid_field
from jetsolve.fit.projection import ProjectionResult, project
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.fit.ratio_fit import project_to_ratio
from jetsolve.formats.jetz import JETZ_VERSION, read_jetz
from jetsolve.formats.registry import read_field

__all__ = ["GridReference", "PreviousFit", "ProjectFrames"]


class PreviousFit(NamedTuple):
    """A written frame read back: its particles and, for a lattice, particles per axis."""

    field: JetField
    counts: tuple | None
    order: int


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

    ``ratio``: every .jetz file R:1 against the raw float32 samples (``orders``: the candidate
    orders of a ratio fit, default both); ``spacing_voxels``: the particle spacing in voxels of
    the frames; ``precision``: the .jetz storage (float32 or float16).
    """

    kind: ClassVar[str] = "project"

    options: dict = dataclasses.field(default_factory=dict)
    ratio: float | None = None
    spacing_voxels: float | None = None
    precision: str = "float32"
    orders: tuple = (0, 1)
    reference: GridReference | None = None

    def __post_init__(self):
        ProjectionOptions(**self.options, precision=self.precision)  # refuse bad options early
        if self.ratio is not None and not self.ratio > 1:
            raise ValueError(f"--ratio must be > 1, got {self.ratio:g}")
        if self.ratio is not None:
            clashes = [
                f"--{name.replace('_', '-')}"
                for name in ("particles", "spacing")
                if self.options.get(name) is not None
            ]
            if self.spacing_voxels is not None:
                clashes.append("--spacing-voxels")
            if self.options.get("layout", "grid") != "grid":
                clashes.append("--layout")
            if clashes:
                raise ValueError(
                    f"--ratio chooses the layout and the particle count: drop {', '.join(clashes)}"
                )
        if not self.orders or any(o not in (0, 1) for o in self.orders):
            raise ValueError(f"--order must be 0 or 1, got {list(self.orders)}")
        object.__setattr__(self, "orders", tuple(int(o) for o in self.orders))

    def fingerprint(self) -> dict:
        return {
            "projection": dict(sorted(self.options.items())),
            "ratio": self.ratio,
            "orders": list(self.orders) if self.ratio is not None else None,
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
        values = {"order": self.orders[0], **self.options, "precision": self.precision}
        if self.spacing_voxels is not None:
            values["spacing"] = self.spacing_voxels * float(np.mean(data.grid.spacing))
        return ProjectionOptions(**values)

    def _fit(self, data: GridField, options, previous, metadata) -> tuple:
        """The frame's fit, and why the previous frame's particles could not start it."""
        refused = None
        if previous is not None:
            warm = options
            if self.ratio is not None:
                if previous.counts is None:
                    refused = "the previous frame's particles are not on a lattice"
                else:
                    # the chain's lattice, its file held to the budget as the ratio fit's is
                    budget = raw_bytes(data.grid.resolution, data.dim) / self.ratio
                    warm = dataclasses.replace(
                        options,
                        counts=previous.counts,
                        order=previous.order,
                        particles=None,
                        max_bytes=int(budget),
                    )
            if refused is None:
                try:
                    return project(data, warm, warm_start=previous.field, metadata=metadata), None
                except ValueError as exc:  # e.g. another layout: fit this frame from scratch
                    refused = str(exc)
        if self.ratio is None:
            return project(data, options, metadata=metadata), refused
        fit = project_to_ratio(data, self.ratio, options, orders=self.orders, metadata=metadata)
        return fit.result, refused

    def run(self, source: Path, target: Path, previous) -> dict:
        data = cell_grid_field(read_field(source))
        reference = self.reference or GridReference.of(source, data)
        reference.check(source, data)
        options = self.projection_options(data)
        result, refused = self._fit(data, options, previous, {"source": Path(source).name})
        Path(target).write_bytes(result.jetz)
        metrics = _metrics(result)
        if refused is not None:
            metrics["warmStartRefused"] = refused
        return metrics

    def load(self, output: Path) -> PreviousFit:
        """The particles of a written frame: the next frame's warm start."""
        particles = read_jetz(output)
        counts = tuple(particles.lattice.shape) if particles.lattice is not None else None
        return PreviousFit(JetField(*particles.field_arrays()), counts, particles.order)


def _metrics(result: ProjectionResult) -> dict:
    r = result.report
    metrics = {k: r[k] for k in ("relativeL2", "particles", "order", "sigma", "layout")}
    metrics.update(
        baselineRelativeL2=r["baseline"]["relativeL2"],
        max=r["max"],
        compressionRatio=r["compressionRatio"],
        method=r["method"],
        iterations=r["iterations"],
        converged=r["converged"],
        fitSeconds=r["seconds"],
        warmStart=r["warmStart"],
    )
    if "ratio" in r:
        metrics["ratioFits"] = r["ratio"]["fits"]
    return metrics
