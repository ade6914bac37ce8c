"""Open a ``.jetz`` particle file as a scene document (the editor's "Import" of a .jetz).

The file is read with jetsolve's own reader (which names the cause of a refusal: not a zip,
truncated, a newer version, a corrupted member ...) after two checks that keep a hostile file
cheap: the zip's declared uncompressed size, and then the particle count against the scene
limit. The scene is checked like a preset's (``check_scene``), so what opens can be saved.
"""

from __future__ import annotations

import io
import zipfile
from typing import Any

from app.core.errors import Invalid, TooLarge
from app.core.settings import Settings
from app.services.preset_content import check_scene
from jetsolve import read_jetz, scene_from_jetz

#: Most bytes a .jetz upload may have (compressed), and once its members are inflated.
MAX_JETZ_BYTES = 64 * 1024 * 1024
MAX_INFLATED_BYTES = 256 * 1024 * 1024


def _inflated_size(body: bytes) -> int | None:
    """The members' declared uncompressed bytes, or None when the body is not a zip."""
    try:
        with zipfile.ZipFile(io.BytesIO(body)) as zf:
            return sum(info.file_size for info in zf.infolist())
    except (zipfile.BadZipFile, EOFError, OSError, ValueError):
        return None  # read_jetz says what is wrong with it


def scene_of_jetz(body: bytes, name: str, settings: Settings) -> dict[str, Any]:
    """The scene of a .jetz file's particles (all free), checked as a preset would be.

    Raises
    ------
    TooLarge
        When the members would inflate past ``MAX_INFLATED_BYTES``.
    Invalid
        At ``/body`` when the file cannot be read (the reader's reason), at ``/particles`` past
        ``max_free_particles``.
    """
    label = name or "the file"
    inflated = _inflated_size(body)
    if inflated is not None and inflated > MAX_INFLATED_BYTES:
        raise TooLarge(
            f"{label} inflates to {inflated:,} bytes; a .jetz may hold at most "
            f"{MAX_INFLATED_BYTES:,}",
            path="/body",
        )
    try:
        particles = read_jetz(body)
    except ValueError as exc:
        raise Invalid(f"cannot read the .jetz file: {exc}", path="/body") from None
    if particles.count > settings.max_free_particles:
        raise Invalid(
            f"{label} holds {particles.count:,} particles; a scene may hold at most "
            f"{settings.max_free_particles:,}",
            path="/particles",
        )
    scene = scene_from_jetz(particles, source=name)
    check_scene(scene, settings, path="")
    return scene
