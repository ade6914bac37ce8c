"""Schema creation and upgrades with Alembic, run from code (no ``alembic.ini``).

Alembic rather than a home-made version table: its revisions are plain Python with
``upgrade``/``downgrade``, it records the applied revision in ``alembic_version``, its
batch mode rewrites SQLite tables for the ``ALTER``s SQLite lacks, and ``alembic
revision --autogenerate`` diffs :data:`app.store.tables.metadata` against a database,
so a later schema change is one generated, reviewed file instead of hand-written SQL
for two dialects.

To add a revision from a shell::

    .venv/bin/alembic -x url=sqlite:///data/jetfield.sqlite3 \\
        -c backend/app/store/migrations/alembic.ini revision --autogenerate -m "..."
"""

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Engine, text

from app.store.db import WRITE_OPTION

MIGRATIONS_DIR = Path(__file__).resolve().parent / "migrations"
MIGRATION_LOCK_KEY = 0x4A45_5446  # "JETF": PostgreSQL advisory lock held while migrating


def alembic_config() -> Config:
    """The Alembic configuration of the store (script location only)."""
    config = Config(str(MIGRATIONS_DIR / "alembic.ini"))
    config.set_main_option("script_location", str(MIGRATIONS_DIR))
    return config


def head_revision() -> str:
    """The newest revision in ``migrations/versions``."""
    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    assert head is not None, "migrations/versions holds no revision"
    return head


def current_revision(engine: Engine) -> str | None:
    """The revision the database is at (None for an empty database)."""
    with engine.connect() as connection:
        return MigrationContext.configure(connection).get_current_revision()


def upgrade_schema(engine: Engine, revision: str = "head") -> None:
    """Create or upgrade the schema to ``revision`` in one transaction.

    The transaction first takes the write lock (SQLite) or an advisory lock
    (PostgreSQL), so two servers starting on the same new database run the
    migrations one after the other (the second finds nothing to do).
    """
    config = alembic_config()
    with engine.connect() as connection:
        connection.execution_options(**{WRITE_OPTION: True})
        with connection.begin():
            if connection.dialect.name == "postgresql":
                connection.execute(
                    text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK_KEY}
                )
            config.attributes["connection"] = connection
            command.upgrade(config, revision)
