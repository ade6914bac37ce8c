"""The preset store: SQLAlchemy engine, tables, Alembic migrations and the repository.

SQLite (the default, a file under ``data/``) and PostgreSQL (``DATABASE_URL``) run the
same code; :func:`open_store` creates or upgrades the schema before returning.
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
    "new_preset_id",
    "open_store",
    "upgrade_schema",
]
