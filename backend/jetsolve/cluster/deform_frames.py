"""The per-frame task of ``jetsolve deform`` over a sequence: every frame moved by one flow.

The scene is solved once per worker process (and again only if its bytes change); each frame
(NPZ or VDB) is deformed by ``deform.frame.deform_frame`` and written in its own format under
its own name in the output folder. Frames are independent: there is nothing to warm-start.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from jetsolve.cluster.manifest import file_sha256, latest_only
from jetsolve.deform.flow import SteadyField
from jetsolve.deform.frame import METHODS, deform_frame
from jetsolve.formats.frame_files import read_frame, write_frame
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene

__all__ = ["DeformFrames"]


@latest_only
def _solved_field(scene: str, sha: str, ridge: float):
    """The solved scene's field (``sha``, the scene file's hash, is part of the key)."""
    return solve_scene(read_scene_file(scene), ridge=ridge).field


@dataclass(frozen=True)
class DeformFrames:
    """Deform every frame by the solved ``scene``'s flow over the edit time ``time``."""

    kind: ClassVar[str] = "deform"

    scene: str
    time: float
    steps: int = 16
    ridge: float = 0.0
    method: str = "grid"
    scene_sha256: str = dataclasses.field(default="", compare=False)

    def __post_init__(self):
        if self.steps < 1:
            raise ValueError(f"--steps must be >= 1, got {self.steps}")
        if self.method not in METHODS:
            raise ValueError(f"--method must be one of {', '.join(METHODS)}, got {self.method!r}")
        object.__setattr__(self, "scene", str(Path(self.scene).resolve()))
        object.__setattr__(self, "scene_sha256", file_sha256(self.scene))

    def fingerprint(self) -> dict:
        return {
            "sceneSha256": self.scene_sha256,
            "time": float(self.time),
            "steps": int(self.steps),
            "ridge": float(self.ridge),
            "method": self.method,
        }

    def output_name(self, source: Path) -> str:
        return Path(source).name

    def prepare(self, sources: Sequence[Path]) -> DeformFrames:
        return self

    def run(self, source: Path, target: Path, previous) -> dict:
        field = _solved_field(self.scene, self.scene_sha256, self.ridge)
        edited, report = deform_frame(
            SteadyField(field), read_frame(source), self.time, self.steps, method=self.method
        )
        write_frame(target, edited)
        return report.to_dict()

    def load(self, output: Path):
        return None
