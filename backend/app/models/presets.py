"""Bodies of ``/api/presets`` and ``/api/gallery``.

Names, descriptions, authors and tags are plain text, stored verbatim: clients must
render them as text, never as HTML. An edit token appears in one answer only, the one that
made the preset (:class:`PresetCreatedPublic`); clients send it back in the
``Authorization`` header, never in a URL.
"""

from datetime import datetime
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, StringConstraints
from pydantic.alias_generators import to_camel

from app.core.json_limits import JsonObject, UnicodeText
from app.core.number_limits import INT64_MAX

PRESET_ID_PATTERN = r"^[A-Za-z0-9_-]{1,40}$"
"""What a share id looks like; anything else is no preset, without asking the store."""
MAX_OWNED_TOKENS = 500
"""Most edit tokens one ``POST /api/presets/owned`` may show."""

_SCENE_DESCRIPTION = (
    "Scene document (shared/schema/scene.schema.json); an older schemaVersion is migrated."
)
_THUMBNAIL_DESCRIPTION = "PNG image as a data URL (data:image/png;base64,...) or bare base64."
_TAGS_DESCRIPTION = "Tags; stored trimmed, lower-cased, de-duplicated and sorted."


class _CamelModel(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True)


class _CamelRequest(_CamelModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, extra="forbid")


class PresetCreate(_CamelRequest):
    """A new preset: its metadata and its first version."""

    name: UnicodeText = Field(min_length=1, examples=["Tornado for shot 12"])
    description: UnicodeText = ""
    author: UnicodeText = ""
    tags: list[UnicodeText] = Field(default_factory=list, description=_TAGS_DESCRIPTION)
    scene: JsonObject = Field(description=_SCENE_DESCRIPTION)
    thumbnail: str | None = Field(default=None, description=_THUMBNAIL_DESCRIPTION)
    published: bool = Field(default=False, description="List it in the team library at once.")


class PresetVersionCreate(_CamelRequest):
    """A new version of an existing preset ("save as new version")."""

    scene: JsonObject = Field(description=_SCENE_DESCRIPTION)
    thumbnail: str | None = Field(default=None, description=_THUMBNAIL_DESCRIPTION)


class PresetUpdate(_CamelRequest):
    """Rename a preset or change its description or tags; a field left out is kept."""

    name: UnicodeText | None = Field(default=None, min_length=1)
    description: UnicodeText | None = None
    tags: list[UnicodeText] | None = Field(default=None, description=_TAGS_DESCRIPTION)


class PresetDuplicate(_CamelRequest):
    """Copy a version (default: the latest) into a new preset; the default name adds " (copy)"."""

    name: UnicodeText | None = Field(default=None, min_length=1)
    version: int | None = Field(default=None, ge=1, le=INT64_MAX)
    author: UnicodeText | None = None


class PresetPublication(_CamelRequest):
    """Put a preset in the team library (``GET /api/presets``) or take it out."""

    published: bool


_PresetIdKey = Annotated[str, StringConstraints(pattern=PRESET_ID_PATTERN)]
_TokenValue = Annotated[str, StringConstraints(min_length=1, max_length=128)]


class PresetOwnedQuery(_CamelRequest):
    """The edit tokens a browser keeps, by preset id: which of these presets are its own?"""

    tokens: dict[_PresetIdKey, _TokenValue] = Field(
        max_length=MAX_OWNED_TOKENS,
        description=f"Preset id -> edit token, at most {MAX_OWNED_TOKENS}.",
        examples=[{"pMb0TmHOmYgNJ8hWgoUzkPN2": "kq3vYkE7m7hF1XUO0n0Yp0v0u5C1Xk2bqK0oXn5zq7A"}],
        json_schema_extra={"additionalProperties": False},
    )


class PresetSummaryPublic(_CamelModel):
    """A preset in a listing.

    ``shareUrl`` is the editor page for the preset (``/p/<id>``); ``id`` is an
    unguessable URL-safe token of 144 random bits.  ``thumbnailUrl`` is the latest
    version's thumbnail, null when it has none.  ``published``: listed in the team library.
    """

    id: str
    name: str
    description: str
    author: str
    tags: list[str]
    created_at: datetime
    updated_at: datetime
    current_version: int
    share_url: str
    thumbnail_url: str | None
    published: bool


class PresetVersionSummaryPublic(_CamelModel):
    """One saved version, without its scene."""

    version: int
    schema_version: int = Field(description="schemaVersion of the scene as stored.")
    created_at: datetime
    share_url: str = Field(description="Editor page opening exactly this version (/p/<id>?v=<n>).")
    thumbnail_url: str | None


class PresetVersionPublic(PresetVersionSummaryPublic):
    """One saved version with its scene, migrated to the current schemaVersion."""

    scene: dict[str, Any]
    migrated_from: int | None = Field(
        description="The stored schemaVersion when the scene was migrated, else null."
    )


class PresetPublic(PresetSummaryPublic):
    """A preset with one of its versions (the latest unless a version was asked for)."""

    version: PresetVersionPublic


class PresetCreatedPublic(PresetPublic):
    """A preset just made (saved or duplicated), with the edit token of its creator."""

    edit_token: str = Field(
        description=(
            "Send as Authorization: Bearer <editToken> to rename, version, publish or delete "
            "the preset. Answered this once: the server keeps only its hash."
        )
    )


class PresetPagePublic(_CamelModel):
    """One page of a listing: ``total`` presets match the search, ``items`` start at ``offset``."""

    items: list[PresetSummaryPublic]
    total: int
    limit: int
    offset: int


class PresetOwnedPagePublic(PresetPagePublic):
    """One page of the presets whose edit token was shown; ``unmatched``: the other ids shown."""

    unmatched: list[str] = Field(
        description="Ids whose token opens no preset (deleted, or not this preset's token)."
    )


class PresetVersionListPublic(_CamelModel):
    """Every version of a preset, oldest first."""

    items: list[PresetVersionSummaryPublic]


class GalleryItemPublic(_CamelModel):
    """A built-in preset (a file in ``examples/``)."""

    slug: str = Field(examples=["tornado"])
    name: str
    description: str
    dim: int
    tags: list[str]
    scene_url: str
    thumbnail_url: str


class GalleryPublic(_CamelModel):
    """The built-in presets, sorted by name."""

    items: list[GalleryItemPublic]


class GalleryScenePublic(GalleryItemPublic):
    """A built-in preset with its scene document."""

    scene: dict[str, Any]
