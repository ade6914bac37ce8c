"""Streamlines of a solved scene written as guide curves (OBJ ``l`` records or PLY).

The one path the CLI (``jetsolve streamlines``) and the REST export share.
"""

from __future__ import annotations

from pathlib import Path

from jetsolve.formats.axes import get_preset
from jetsolve.formats.polylines import prepare_lines, write_obj, write_ply
from jetsolve.trace.scene_lines import PreviewSettings, iter_scene_batches

__all__ = ["write_streamlines"]


def write_streamlines(
    solution, path, format: str, preset: str = "identity", *, max_lines: int = 200, seed: int = 0
) -> dict:
    """Trace up to ``max_lines`` streamlines of ``solution`` and write them; returns a report.

    ``format`` is "obj" or "ply"; 2D lines get z = 0.  ``path`` is written in place
    (callers that need atomic writes pass a temporary path).
    """
    if format not in ("obj", "ply"):
        raise ValueError(f"streamline format must be obj or ply, got {format!r}")
    settings = PreviewSettings(max_lines=max_lines, seed=seed)
    traced = [line for batch in iter_scene_batches(solution, settings) for line in batch][
        : settings.max_lines
    ]
    lines = prepare_lines([line.points for line in traced], get_preset(preset))
    if format == "obj":
        write_obj(Path(path), lines)
    else:
        write_ply(Path(path), lines, [line.speeds for line in traced if len(line.points) >= 2])
    return {
        "format": format,
        "lines": len(lines),
        "points": int(sum(len(l) for l in lines)),
        "preset": preset,
    }
