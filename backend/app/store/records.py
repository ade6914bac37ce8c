"""What the repository returns: frozen records, and its lookup errors.

The lookup errors are :class:`app.core.errors.NotFound`: a route that meets one answers 404
with its message, with no mapping of its own.
"""

from dataclasses import dataclass
from datetime import datetime

from app.core.errors import NotFound


class PresetNotFound(NotFound, LookupError):
    """No preset has this id."""

    def __init__(self, preset_id: str) -> None:
        super().__init__(f"no preset with id {preset_id!r}")
        self.preset_id = preset_id


class VersionNotFound(NotFound, LookupError):
    """The preset exists but has no such version."""

    def __init__(self, preset_id: str, version: int, latest: int) -> None:
        super().__init__(f"preset {preset_id!r} has no version {version} (versions 1 to {latest})")
        self.preset_id = preset_id
        self.version = version
        self.latest = latest


@dataclass(frozen=True)
class PresetRecord:
    """A preset's metadata.

    ``current_version`` is the number of its latest version; ``has_thumbnail`` tells
    whether that version has a thumbnail. ``published``: listed in the team library;
    ``has_owner``: an edit token exists (presets saved before edit tokens have none and
    cannot be changed). The token's hash stays in the store.
    """

    id: str
    name: str
    description: str
    author: str
    tags: tuple[str, ...]
    created_at: datetime
    updated_at: datetime
    current_version: int
    has_thumbnail: bool
    published: bool
    has_owner: bool


@dataclass(frozen=True)
class VersionSummary:
    """One version without its scene."""

    preset_id: str
    version: int
    schema_version: int
    has_thumbnail: bool
    created_at: datetime


@dataclass(frozen=True)
class VersionRecord:
    """One version with its scene (JSON text as stored) and thumbnail (PNG bytes or None)."""

    preset_id: str
    version: int
    schema_version: int
    scene_json: str
    thumbnail: bytes | None
    created_at: datetime


@dataclass(frozen=True)
class PresetPage:
    """One page of a listing: ``total`` presets match, ``items`` start at ``offset``."""

    items: tuple[PresetRecord, ...]
    total: int
    limit: int
    offset: int
