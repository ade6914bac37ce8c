"""The preset library: save, search, open, rename, duplicate and delete presets and versions.

Every scene is checked on the way in (:mod:`app.services.preset_content`) and migrated to the
current ``schemaVersion`` on the way out. A preset or version that does not exist raises the
store's ``PresetNotFound`` or ``VersionNotFound``, both :class:`app.core.errors.NotFound`.

Ownership: saving or duplicating makes a new edit token, answered once to the creator
(:class:`CreatedPreset`); every change of an existing preset (rename, new version, publish,
delete) first asks the request's :class:`app.core.dependencies.EditAuthority` whether it fits
the preset's owner, and raises :class:`EditRefused` (403) when not. Reading needs only the id.
The team library lists published presets; a browser lists its own by showing their tokens.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from fastapi import status

from app.core.dependencies import EditAuthority
from app.core.errors import AppError, NotFound
from app.core.number_limits import INT64_MAX
from app.core.settings import Settings
from app.models.presets import PRESET_ID_PATTERN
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
    new_edit_token,
    token_hash,
)

#: What a share id looks like; anything else is no preset, without asking the store.
ID_PATTERN = PRESET_ID_PATTERN

SortKey = Literal["updated", "created", "name"]


class EditRefused(AppError):
    """The request's authority is not the preset's owner (or the preset has no owner): 403."""

    status_code = status.HTTP_403_FORBIDDEN


@dataclass(frozen=True)
class OpenedPreset:
    """A preset with one of its versions, the scene migrated to the current version."""

    preset: PresetRecord
    version: VersionRecord
    scene: LoadedScene


@dataclass(frozen=True)
class CreatedPreset:
    """A preset just made, with its edit token: the only time the token leaves the server."""

    opened: OpenedPreset
    edit_token: str


@dataclass(frozen=True)
class OwnedPage:
    """One page of the presets whose token was shown; ``unmatched``: the ids that matched none."""

    page: PresetPage
    unmatched: tuple[str, ...]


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


def authorize(store: PresetRepository, preset_id: str, authority: EditAuthority) -> None:
    """Return when ``authority`` may change the preset; :class:`EditRefused` when it may not.

    Raises ``PresetNotFound`` (404) first, so a wrong token says nothing a read would not.
    """
    owner = store.owner_token_hash(preset_id)
    if owner is None:
        raise EditRefused(
            f"preset {preset_id!r} has no owner (it was saved before edit tokens): it is "
            "read-only; duplicate it to change a copy"
        )
    if not authority.permits(owner):
        raise EditRefused(f"this edit token does not belong to preset {preset_id!r}")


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
    published: bool = False,
) -> CreatedPreset:
    """Save a scene as a new preset (its version 1), owned by the new edit token."""
    _check_metadata(settings, name=name, author=author, description=description)
    clean_tags = check_tags(tags)
    png = decode_thumbnail(thumbnail, settings)
    checked = check_scene(scene, settings)
    token = new_edit_token()
    preset = store.create(
        name,
        checked.json_text,
        checked.schema_version,
        description=description,
        author=author,
        tags=clean_tags,
        thumbnail=png,
        edit_token_hash=token_hash(token),
        published=published,
    )
    return CreatedPreset(open_version(store, preset.id, 1), token)


def search(
    store: PresetRepository,
    *,
    query: str | None,
    tag: str | None,
    sort: SortKey,
    descending: bool,
    limit: int,
    offset: int,
) -> PresetPage:
    """One page of the team library: published presets whose name contains ``query``, with ``tag``.

    Never every preset: one that is not published is found by its id or by its owner.
    """
    return store.search(
        query=query,
        tag=tag.strip().lower() if tag is not None else None,
        sort=sort,
        descending=descending,
        limit=limit,
        offset=offset,
        published=True,
    )


def owned(
    store: PresetRepository,
    tokens: dict[str, str],
    *,
    query: str | None,
    tag: str | None,
    sort: SortKey,
    descending: bool,
    limit: int,
    offset: int,
) -> OwnedPage:
    """One page of the presets whose edit token is among ``tokens`` (id -> token), published or not.

    The ids that open nothing (deleted presets, wrong tokens) are answered apart, so that the
    browser can forget them.
    """
    mine = store.owned(tokens)
    page = store.search(
        query=query,
        tag=tag.strip().lower() if tag is not None else None,
        sort=sort,
        descending=descending,
        limit=limit,
        offset=offset,
        ids=mine,
    )
    return OwnedPage(page, tuple(sorted(set(tokens) - mine)))


def update(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    authority: EditAuthority,
    *,
    name: str | None,
    description: str | None,
    tags: list[str] | None,
) -> PresetRecord:
    """Change the metadata given (None: kept); versions are untouched."""
    authorize(store, preset_id, authority)
    _check_metadata(settings, name=name, description=description)
    clean_tags = check_tags(tags) if tags is not None else None
    return store.update(preset_id, name=name, description=description, tags=clean_tags)


def publish(
    store: PresetRepository, preset_id: str, authority: EditAuthority, published: bool
) -> PresetRecord:
    """Put the preset in the team library (``published``) or take it out."""
    authorize(store, preset_id, authority)
    return store.set_published(preset_id, published)


def delete(store: PresetRepository, preset_id: str, authority: EditAuthority) -> None:
    """Delete the preset and all its versions."""
    authorize(store, preset_id, authority)
    store.delete(preset_id)


def duplicate(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    *,
    name: str | None,
    version: int | None,
    author: str | None,
) -> CreatedPreset:
    """Copy one version (None: the latest) into a new preset; the default name adds " (copy)".

    Anyone with the id may: the copy is the copier's, with a new edit token, unpublished.
    """
    source = store.get(preset_id)
    name = name if name is not None else f"{source.name} (copy)"[: settings.max_name_length]
    _check_metadata(settings, name=name, author=author)
    token = new_edit_token()
    copy = store.duplicate(
        preset_id, name=name, version=version, author=author, edit_token_hash=token_hash(token)
    )
    return CreatedPreset(open_version(store, copy.id, 1), token)


def versions(store: PresetRepository, preset_id: str) -> tuple[VersionSummary, ...]:
    """Every saved version, oldest first."""
    return store.list_versions(preset_id)


def add_version(
    store: PresetRepository,
    settings: Settings,
    preset_id: str,
    authority: EditAuthority,
    *,
    scene: dict,
    thumbnail: str | None,
) -> OpenedPreset:
    """Save the scene as the preset's next version."""
    authorize(store, preset_id, authority)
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
    if version is not None and not 1 <= version <= INT64_MAX:
        return f"version must be 1 to {INT64_MAX}, got {version}"
    try:
        store().get_version(preset_id, version)
    except (PresetNotFound, VersionNotFound) as exc:
        return str(exc)
    return None
