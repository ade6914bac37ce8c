"""What goes into and comes out of the preset store: checks, limits and scene migration.

Every check raises :class:`app.errors.ApiError` with the JSON pointer of the offending
field of the request body: 413 for content too large (scene, thumbnail, body), 422 for
invalid content.  Text (names, descriptions, authors) is kept verbatim.
"""

import base64
import binascii
import json
from dataclasses import dataclass
from typing import Any

from fastapi import status

from app.errors import ApiError
from app.limits import particle_count_problem
from app.settings import Settings
from jetsolve.errors import SceneError
from jetsolve.scene import document as scene_format

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DATA_URL_PREFIX = "data:image/png;base64,"
MAX_TAGS = 20
MAX_TAG_LENGTH = 40
BODY_OVERHEAD_BYTES = 64 * 1024
"""Allowance for everything in a request body besides the scene and the thumbnail."""


@dataclass(frozen=True)
class CheckedScene:
    """A scene accepted for storage: compact JSON text of the current schema version."""

    json_text: str
    schema_version: int


@dataclass(frozen=True)
class LoadedScene:
    """A stored scene brought to the current version; ``migrated_from`` is the stored version if older."""

    document: dict[str, Any]
    migrated_from: int | None


def request_body_limit(settings: Settings) -> int:
    """Largest request body a preset route reads (bytes): scene + base64 thumbnail + overhead."""
    return settings.max_preset_bytes + (4 * settings.max_thumbnail_bytes) // 3 + BODY_OVERHEAD_BYTES


def compact_json(document: Any) -> str:
    """JSON text without spaces, non-ASCII kept (what the store holds and the size limit counts)."""
    return json.dumps(document, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def check_scene(scene: dict[str, Any], settings: Settings, path: str = "/scene") -> CheckedScene:
    """Check size and particle count, migrate an older version forward, validate.

    Raises
    ------
    ApiError
        413 at ``path`` past ``max_preset_bytes``; 422 at ``path/particles`` past
        ``max_particles``; 422 at ``path`` + the scene's own pointer for the first
        schema or semantic error (a newer ``schemaVersion`` says so).
    """
    try:
        size = len(compact_json(scene).encode("utf-8"))
    except ValueError:
        size = 0  # NaN or Infinity: validate_scene below names the value
    if size > settings.max_preset_bytes:
        raise ApiError(
            status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
            path,
            f"the scene is {size} bytes as JSON; a preset may be at most {settings.max_preset_bytes} bytes",
        )
    problem = particle_count_problem(
        scene.get("particles"), settings.max_particles, settings.max_free_particles
    )
    if problem:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, path + "/particles", problem)
    try:
        current = scene_format.migrate(scene)
        scene_format.validate_scene(current)
    except SceneError as exc:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, path + exc.path, exc.message) from exc
    return CheckedScene(json_text=compact_json(current), schema_version=scene_format.SCHEMA_VERSION)


def load_scene(json_text: str, stored_version: int) -> LoadedScene:
    """A stored scene, migrated forward when it was saved with an older ``schemaVersion``.

    Raises
    ------
    ApiError
        409 at ``/scene/schemaVersion`` when the stored scene is newer than this server
        supports (written by a newer Jetfield sharing the database).
    """
    document = json.loads(json_text)
    try:
        current = scene_format.migrate(document)
    except SceneError as exc:
        raise ApiError(
            status.HTTP_409_CONFLICT,
            "/scene" + exc.path,
            f"this preset cannot be opened: {exc.message}",
        ) from exc
    migrated_from = stored_version if stored_version != scene_format.SCHEMA_VERSION else None
    return LoadedScene(document=current, migrated_from=migrated_from)


def check_text(value: str, limit: int, path: str, what: str, *, blank_ok: bool = True) -> str:
    """``value`` unchanged, or ApiError 422 when longer than ``limit`` characters (or blank)."""
    if not blank_ok and not value.strip():
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, path, f"{what} must not be blank")
    if len(value) > limit:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            path,
            f"{what} may be at most {limit} characters, got {len(value)}",
        )
    return value


def check_tags(tags: list[str], path: str = "/tags") -> list[str]:
    """Trimmed, lower-cased, de-duplicated tags; ApiError 422 for too many, empty or long ones."""
    if len(tags) > MAX_TAGS:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY, path, f"at most {MAX_TAGS} tags, got {len(tags)}"
        )
    out = []
    for i, tag in enumerate(tags):
        clean = tag.strip().lower()
        if not clean:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY, f"{path}/{i}", "a tag must not be blank"
            )
        if len(clean) > MAX_TAG_LENGTH:
            raise ApiError(
                status.HTTP_422_UNPROCESSABLE_ENTITY,
                f"{path}/{i}",
                f"a tag may be at most {MAX_TAG_LENGTH} characters, got {len(clean)}",
            )
        out.append(clean)
    return sorted(set(out))


def decode_thumbnail(
    value: str | None, settings: Settings, path: str = "/thumbnail"
) -> bytes | None:
    """PNG bytes of a data URL (or bare base64); None for None.

    Raises
    ------
    ApiError
        413 past ``max_thumbnail_bytes``; 422 when it is not base64 or not a PNG.
    """
    if value is None:
        return None
    text = value[len(DATA_URL_PREFIX) :] if value.startswith(DATA_URL_PREFIX) else value
    limit = settings.max_thumbnail_bytes
    too_large = f"the thumbnail may be at most {limit} bytes"
    if len(text) > 4 * (limit // 3 + 1):
        raise ApiError(status.HTTP_413_REQUEST_ENTITY_TOO_LARGE, path, too_large)
    try:
        data = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError) as exc:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            path,
            "the thumbnail must be a base64 PNG data URL",
        ) from exc
    if len(data) > limit:
        raise ApiError(
            status.HTTP_413_REQUEST_ENTITY_TOO_LARGE, path, f"{too_large}, got {len(data)}"
        )
    if not data.startswith(PNG_SIGNATURE):
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY, path, "the thumbnail is not a PNG image"
        )
    return data
