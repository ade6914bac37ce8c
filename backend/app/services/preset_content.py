"""What goes into and comes out of the preset store: checks, limits and scene migration.

Every check raises :class:`app.core.errors.TooLarge` (content too large: scene, thumbnail,
body) or :class:`app.core.errors.Invalid` (invalid content) with the JSON pointer of the
offending field of the request body. Text (names, descriptions, authors) is kept verbatim.
"""

import base64
import binascii
import json
from dataclasses import dataclass
from typing import Any

from app.core.errors import Conflict, Invalid, TooLarge
from app.core.limits import check_particle_count
from app.core.settings import Settings
from jetsolve import SceneError, migrate, validate_scene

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
    """A stored scene brought to the current version.

    ``migrated_from`` is the stored version when it was older, else None.
    """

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
    TooLarge
        At ``path`` past ``max_preset_bytes``.
    Invalid
        At ``path/particles`` past the particle limits; at ``path`` + the scene's own pointer
        for the first schema or semantic error (a newer ``schemaVersion`` says so).
    """
    try:
        size = len(compact_json(scene).encode("utf-8"))
    except ValueError:
        size = 0  # NaN or Infinity: validate_scene below names the value
    if size > settings.max_preset_bytes:
        raise TooLarge(
            f"the scene is {size} bytes as JSON; "
            f"a preset may be at most {settings.max_preset_bytes} bytes",
            path=path,
        )
    check_particle_count(scene, settings, path + "/particles")
    try:
        current = migrate(scene)
        validate_scene(current)
    except SceneError as exc:
        raise Invalid(exc.message, path=path + exc.path) from exc
    return CheckedScene(json_text=compact_json(current), schema_version=_version_of(current))


def _version_of(migrated: dict[str, Any]) -> int:
    """The ``schemaVersion`` of a document ``migrate`` returned: the current one."""
    return int(migrated["schemaVersion"])


def load_scene(json_text: str, stored_version: int) -> LoadedScene:
    """A stored scene, migrated forward when it was saved with an older ``schemaVersion``.

    Raises
    ------
    Conflict
        At ``/scene/schemaVersion`` when the stored scene is newer than this server supports
        (written by a newer Jetfield sharing the database).
    """
    document = json.loads(json_text)
    try:
        current = migrate(document)
    except SceneError as exc:
        raise Conflict(
            f"this preset cannot be opened: {exc.message}", path="/scene" + exc.path
        ) from exc
    migrated_from = stored_version if stored_version != _version_of(current) else None
    return LoadedScene(document=current, migrated_from=migrated_from)


def check_text(value: str, limit: int, path: str, what: str, *, blank_ok: bool = True) -> str:
    """``value`` unchanged; :class:`Invalid` when longer than ``limit`` characters (or blank)."""
    if not blank_ok and not value.strip():
        raise Invalid(f"{what} must not be blank", path=path)
    if len(value) > limit:
        raise Invalid(f"{what} may be at most {limit} characters, got {len(value)}", path=path)
    return value


def check_tags(tags: list[str], path: str = "/tags") -> list[str]:
    """Trimmed, lower-cased, de-duplicated tags; :class:`Invalid` for too many, empty or long."""
    if len(tags) > MAX_TAGS:
        raise Invalid(f"at most {MAX_TAGS} tags, got {len(tags)}", path=path)
    out = []
    for i, tag in enumerate(tags):
        clean = tag.strip().lower()
        if not clean:
            raise Invalid("a tag must not be blank", path=f"{path}/{i}")
        if len(clean) > MAX_TAG_LENGTH:
            raise Invalid(
                f"a tag may be at most {MAX_TAG_LENGTH} characters, got {len(clean)}",
                path=f"{path}/{i}",
            )
        out.append(clean)
    return sorted(set(out))


def decode_thumbnail(
    value: str | None, settings: Settings, path: str = "/thumbnail"
) -> bytes | None:
    """PNG bytes of a data URL (or bare base64); None for None.

    Raises
    ------
    TooLarge
        Past ``max_thumbnail_bytes``.
    Invalid
        When it is not base64 or not a PNG.
    """
    if value is None:
        return None
    text = value[len(DATA_URL_PREFIX) :] if value.startswith(DATA_URL_PREFIX) else value
    limit = settings.max_thumbnail_bytes
    too_large = f"the thumbnail may be at most {limit} bytes"
    if len(text) > 4 * (limit // 3 + 1):
        raise TooLarge(too_large, path=path)
    try:
        data = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError) as exc:
        raise Invalid("the thumbnail must be a base64 PNG data URL", path=path) from exc
    if len(data) > limit:
        raise TooLarge(f"{too_large}, got {len(data)}", path=path)
    if not data.startswith(PNG_SIGNATURE):
        raise Invalid("the thumbnail is not a PNG image", path=path)
    return data
