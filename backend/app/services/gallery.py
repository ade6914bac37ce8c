"""The built-in gallery: the scenes in ``examples/`` and their streamline thumbnails.

A file's slug is its name without ``.json``.  Tags are the document's ``meta.tags``
(when a list of strings) plus tags derived from its content: ``2d``/``3d``, the element
types, ``1-jets`` when a particle or element is of order 1, ``constrained`` when the
scene needs a solve.  Thumbnails are rendered once per file content (keyed by its
SHA-256) and kept in memory.
"""

import hashlib
import json
import logging
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app.core.errors import NotFound
from app.services.streamline_png import render_streamlines
from jetsolve import SceneError, migrate, parse_scene, streamlines_for_scene, validate_scene

logger = logging.getLogger("app.gallery")

THUMBNAIL_LINES = 80
"""Most streamlines in a gallery thumbnail."""
THUMBNAIL_MAX_STEPS = 400
"""Most integration steps per line direction in a thumbnail."""


@dataclass(frozen=True)
class GalleryEntry:
    """One built-in scene; ``document`` is migrated to the current schema version."""

    slug: str
    name: str
    description: str
    dim: int
    tags: tuple[str, ...]
    document: dict[str, Any]
    digest: str


def derive_tags(document: dict[str, Any]) -> tuple[str, ...]:
    """Sorted tags of a valid scene document (see the module docstring)."""
    tags: set[str] = set()
    meta = document.get("meta")
    if isinstance(meta, dict) and isinstance(meta.get("tags"), list):
        tags.update(t.strip().lower() for t in meta["tags"] if isinstance(t, str) and t.strip())
    tags.add(f"{document['dim']}d")
    tags.update(e["type"] for e in document["elements"])
    orders = [p["order"] for p in document["particles"]] + [
        e.get("order", 0) for e in document["elements"]
    ]
    if 1 in orders:
        tags.add("1-jets")
    if parse_scene(document).is_constrained:
        tags.add("constrained")
    return tuple(sorted(tags))


def _entry(path: Path) -> GalleryEntry:
    raw = path.read_bytes()
    document = migrate(json.loads(raw.decode("utf-8-sig")))
    validate_scene(document)
    return GalleryEntry(
        slug=path.stem,
        name=document.get("name") or path.stem,
        description=document.get("description") or "",
        dim=document["dim"],
        tags=derive_tags(document),
        document=document,
        digest=hashlib.sha256(raw).hexdigest(),
    )


_catalog_lock = threading.Lock()
_catalog: dict[Path, tuple[tuple, tuple[GalleryEntry, ...]]] = {}


def _signature(files: list[Path]) -> tuple:
    return tuple((f.name, f.stat().st_mtime_ns, f.stat().st_size) for f in files)


def load_gallery(examples_dir: Path) -> tuple[GalleryEntry, ...]:
    """The valid scenes of ``examples_dir``, sorted by name; re-read only when a file changes.

    A file that is not a valid scene is left out and logged (the gallery still works).
    """
    files = sorted(examples_dir.glob("*.json")) if examples_dir.is_dir() else []
    signature = _signature(files)
    with _catalog_lock:
        cached = _catalog.get(examples_dir)
        if cached is not None and cached[0] == signature:
            return cached[1]
        entries = []
        for path in files:
            try:
                entries.append(_entry(path))
            except (OSError, UnicodeDecodeError, json.JSONDecodeError, SceneError) as exc:
                logger.warning("gallery: skipping %s: %s", path.name, exc)
        result = tuple(sorted(entries, key=lambda e: (e.name.casefold(), e.slug)))
        _catalog[examples_dir] = (signature, result)
        return result


def find(examples_dir: Path, slug: str) -> GalleryEntry:
    """The built-in scene ``slug``; :class:`NotFound` when there is none."""
    for entry in load_gallery(examples_dir):
        if entry.slug == slug:
            return entry
    raise NotFound(f"no built-in preset named {slug!r}")


def render_thumbnail(entry: GalleryEntry) -> bytes:
    """A PNG of the scene's streamlines (x-y projection for 3D scenes), freshly rendered."""
    result = streamlines_for_scene(
        entry.document, max_lines=THUMBNAIL_LINES, max_steps=THUMBNAIL_MAX_STEPS
    )
    scene = result.solution.scene
    lines = [(line.points, line.speeds) for line in result.lines]
    return render_streamlines(lines, scene.bounds_min, scene.bounds_max)


class ThumbnailCache:
    """Rendered gallery thumbnails by content digest; each is rendered at most once."""

    def __init__(self) -> None:
        self._images: dict[str, bytes] = {}
        self._locks: dict[str, threading.Lock] = {}
        self._guard = threading.Lock()

    def get(self, entry: GalleryEntry) -> bytes:
        """The entry's PNG, rendering it on the first call (other callers wait for it)."""
        with self._guard:
            image = self._images.get(entry.digest)
            if image is not None:
                return image
            lock = self._locks.setdefault(entry.digest, threading.Lock())
        with lock:
            image = self._images.get(entry.digest)
            if image is None:
                image = render_thumbnail(entry)
                with self._guard:
                    self._images[entry.digest] = image
            return image


THUMBNAILS = ThumbnailCache()
"""The process-wide cache (rendered images depend only on file content)."""


def thumbnail(entry: GalleryEntry) -> bytes:
    """The entry's PNG, from the process-wide cache."""
    return THUMBNAILS.get(entry)
