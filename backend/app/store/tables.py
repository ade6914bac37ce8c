"""The store's tables (SQLAlchemy Core); Alembic migrations create and change them.

``presets`` holds one row per preset (its share id, names, the number of its latest version,
the hash of its edit token and whether it is published to the team library), ``preset_tags``
its tags, ``preset_versions`` every saved scene.  Deleting a preset deletes its tags and
versions (``ON DELETE CASCADE``).
"""

from datetime import UTC, datetime

from sqlalchemy import (
    Boolean,
    Column,
    DateTime,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Table,
    Text,
    TypeDecorator,
    false,
)

ID_LENGTH = 40
"""Column width of a share id (``secrets.token_urlsafe(18)`` is 24 characters)."""

TOKEN_HASH_LENGTH = 64
"""Column width of an edit token's hash (SHA-256, hex)."""


class UTCDateTime(TypeDecorator):
    """A timezone-aware UTC datetime on every backend (SQLite stores none)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect) -> datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError(f"timestamps must be timezone-aware, got {value!r}")
        value = value.astimezone(UTC)
        return value.replace(tzinfo=None) if dialect.name == "sqlite" else value

    def process_result_value(self, value: datetime | None, dialect) -> datetime | None:
        if value is None:
            return None
        return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


metadata = MetaData(
    naming_convention={
        "ix": "ix_%(column_0_label)s",
        "uq": "uq_%(table_name)s_%(column_0_name)s",
        "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
        "pk": "pk_%(table_name)s",
    }
)

presets = Table(
    "presets",
    metadata,
    Column("id", String(ID_LENGTH), primary_key=True),
    Column("name", Text, nullable=False),
    Column("name_folded", Text, nullable=False, doc="casefold() of name, for search"),
    Column("description", Text, nullable=False),
    Column("author", Text, nullable=False),
    Column("created_at", UTCDateTime, nullable=False),
    Column("updated_at", UTCDateTime, nullable=False),
    Column("current_version", Integer, nullable=False),
    Column(
        "edit_token_hash",
        String(TOKEN_HASH_LENGTH),
        nullable=True,
        doc="SHA-256 (hex) of the edit token; NULL: no owner, nobody may change the preset",
    ),
    Column(
        "published",
        Boolean,
        nullable=False,
        server_default=false(),
        doc="listed in the team library (GET /api/presets)",
    ),
)
Index("ix_presets_updated_at", presets.c.updated_at)
Index("ix_presets_created_at", presets.c.created_at)
Index("ix_presets_published", presets.c.published)

preset_tags = Table(
    "preset_tags",
    metadata,
    Column(
        "preset_id",
        String(ID_LENGTH),
        ForeignKey("presets.id", ondelete="CASCADE"),
        primary_key=True,
    ),
    Column("tag", String(64), primary_key=True),
)
Index("ix_preset_tags_tag", preset_tags.c.tag)

preset_versions = Table(
    "preset_versions",
    metadata,
    Column(
        "preset_id",
        String(ID_LENGTH),
        ForeignKey("presets.id", ondelete="CASCADE"),
        primary_key=True,
    ),
    Column("version", Integer, primary_key=True),
    Column("schema_version", Integer, nullable=False),
    Column("scene", Text, nullable=False, doc="the scene document as JSON text"),
    Column("thumbnail", LargeBinary, nullable=True, doc="PNG bytes"),
    Column("created_at", UTCDateTime, nullable=False),
)
