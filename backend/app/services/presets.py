"""The preset library: save, search, open, rename, duplicate and delete presets and versions.

Every scene is checked on the way in (:mod:`app.services.preset_content`) and migrated to the
current ``schemaVersion`` on the way out. A preset or version that does not exist raises the
store's ``PresetNotFound`` or ``VersionNotFound``, both :class:`app.core.errors.NotFound`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from app.core.errors import NotFound
from app.core.settings import Settings
from app.services.preset_content import (
    LoadedScene,
    check_scene,
    check_tags,
    check_text,
    decode_thumbnail,
    load_scene,
)
from app.store import (
    PresetNotFound,
    PresetPage,
    PresetRecord,
    PresetRepository,
    VersionNotFound,
    VersionRecord,
    VersionSummary,
)

#: What a share id looks like; anything else is no preset, without asking the store.
ID_PATTERN = r"^[A-Za-z0-9_-]{1,40}$"


@dataclass(frozen=True)
class OpenedPreset:
    """A preset with one of its versions, the scene migrated to the current version."""

    preset: PresetRecord
    version: VersionRecord
    scene: LoadedScene


def _check_metadata(settings: Settings, **fields: str | None) -> None:
    limits = {
        "name": (settings.max_name_length, False),
        "author": (settings.max_name_length, True),
        "description": (settings.max_description_length, True),
    }
    for key, value in fields.items():
        if value is not None:
            limit, blank_ok = limits[key]
            check_text(value, limit, f"/{key}", key, blank_ok=blank_ok)


def open_version(store: PresetRepository, preset_id: str, version: int | None) -> OpenedPreset:
    """The preset with ``version`` (None: the latest); ``Conflict`` for a scene too new."""
    preset, record = store.get_version(preset_id, version)
    return OpenedPreset(preset, record, load_scene(record.scene_json, record.schema_version))


def create(
    store: PresetRepository,
    settings: Settings,
    *,
    name: str,
    description: str,
    author: str,
    tags: list[str],
    scene: dict,
    thumbnail: str | None,
) -> OpenedPreset:
    """Save a scene as a new preset (its version 1)."""
    _check_metadata(settings, name=name, author=author, description=description)
    clean_tags = check_tags(tags)
    png = decode_thumbnail(thumbnail, settings)
    checked = check_scene(scene, settings)
    preset = store.create(
        name,
        checked.json_text,
        checked.schema_version,
        description=description,
        author=author,
        tags=clean_tags,
        thumbnail=png,
    )
    return open_version(store, preset.id, 1)


def search(
    store: PresetRepository,
    *,
    query: str | None,
    tag: str | None,
    sort: Literal["updated", "created", "name"],
    descending: bool,
    limit: int,
    offset: int,
) -> PresetPage:
    """One page of presets whose name contains ``query`` and that carry ``tag``."""
    return store.search(
        query=query,
        tag=tag.strip().lower() if tag is not None else None,
        sort=sort,
        descending=descending,
        limit=limit,
        offset=offset,
    )


def update(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    *,
    name: str | None,
    description: str | None,
    tags: list[str] | None,
) -> PresetRecord:
    """Change the metadata given (None: kept); versions are untouched."""
    _check_metadata(settings, name=name, description=description)
    clean_tags = check_tags(tags) if tags is not None else None
    return store.update(preset_id, name=name, description=description, tags=clean_tags)


def delete(store: PresetRepository, preset_id: str) -> None:
    """Delete the preset and all its versions."""
    store.delete(preset_id)


def duplicate(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    *,
    name: str | None,
    version: int | None,
    author: str | None,
) -> OpenedPreset:
    """Copy one version (None: the latest) into a new preset; the default name adds " (copy)"."""
    source = store.get(preset_id)
    name = name if name is not None else f"{source.name} (copy)"[: settings.max_name_length]
    _check_metadata(settings, name=name, author=author)
    copy = store.duplicate(preset_id, name=name, version=version, author=author)
    return open_version(store, copy.id, 1)


def versions(store: PresetRepository, preset_id: str) -> tuple[VersionSummary, ...]:
    """Every saved version, oldest first."""
    return store.list_versions(preset_id)


def add_version(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    *,
    scene: dict,
    thumbnail: str | None,
) -> OpenedPreset:
    """Save the scene as the preset's next version."""
    png = decode_thumbnail(thumbnail, settings)
    checked = check_scene(scene, settings)
    saved = store.add_version(preset_id, checked.json_text, checked.schema_version, thumbnail=png)
    return open_version(store, preset_id, saved.version)


def thumbnail(store: PresetRepository, preset_id: str, version: int | None) -> bytes:
    """The PNG thumbnail of ``version`` (None: the latest); :class:`NotFound` when it has none."""
    _, record = store.get_version(preset_id, version)
    if record.thumbnail is None:
        raise NotFound(f"version {record.version} of preset {preset_id!r} has no thumbnail")
    return record.thumbnail


def share_link_problem(
    store: Callable[[], PresetRepository], preset_id: str, version: int | None
) -> str | None:
    """Why the share link of ``preset_id`` (and ``version``) opens nothing, or None.

    ``store`` is called only for a well-formed link, so a stray URL never opens the database.
    """
    if re.fullmatch(ID_PATTERN, preset_id) is None:
        return f"no preset with id {preset_id!r}"
    if version is not None and version < 1:
        return f"version must be >= 1, got {version}"
    try:
        store().get_version(preset_id, version)
    except (PresetNotFound, VersionNotFound) as exc:
        return str(exc)
    return None
