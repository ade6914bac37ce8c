"""The preset store: SQLAlchemy engine, tables, Alembic migrations and the repository.

SQLite (the default, a file under ``data/``) and PostgreSQL (``DATABASE_URL``) run the
same code; :func:`open_store` creates or upgrades the schema before returning. Edit tokens
(:mod:`app.store.tokens`) are made here and kept only as hashes.
"""

from app.store.db import DEFAULT_DATABASE_PATH, database_url, make_engine
from app.store.migrate import upgrade_schema
from app.store.records import (
    PresetNotFound,
    PresetPage,
    PresetRecord,
    VersionNotFound,
    VersionRecord,
    VersionSummary,
)
from app.store.repository import PresetRepository, new_preset_id, open_store
from app.store.tokens import new_edit_token, token_hash, token_matches, well_formed

__all__ = [
    "DEFAULT_DATABASE_PATH",
    "PresetNotFound",
    "PresetPage",
    "PresetRecord",
    "PresetRepository",
    "VersionNotFound",
    "VersionRecord",
    "VersionSummary",
    "database_url",
    "make_engine",
    "new_edit_token",
    "new_preset_id",
    "open_store",
    "token_hash",
    "token_matches",
    "upgrade_schema",
    "well_formed",
]
