"""The database engine: URL resolution and per-connection SQLite settings.

SQLite connections get ``journal_mode=WAL`` (readers never block the writer),
``foreign_keys=ON`` (versions cannot outlive their preset), ``busy_timeout`` (a writer
waits for the lock instead of failing) and ``synchronous=FULL``.

Notes
-----
Why ``synchronous=FULL`` rather than ``NORMAL``: in WAL mode both survive ``kill -9``
of the server (a commit has been written to the WAL file before it returns, and the
OS keeps it), but only ``FULL`` fsyncs the WAL on every commit, so an acknowledged
save also survives an OS crash or power loss.  The price is one fsync per save, which
is nothing at the rate people save presets.

Why write transactions start with ``BEGIN IMMEDIATE``: a deferred transaction that
reads and then writes can fail at once with "database is locked" when another writer
committed in between (the busy timeout does not apply to that case).  Taking the
write lock up front makes concurrent writers queue on ``busy_timeout`` instead.
Connections that pass ``execution_options(jetfield_write=True)`` get it; reads use a
plain deferred ``BEGIN`` and run beside the writer.
"""

from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url

from app.core.settings import REPO_ROOT

DEFAULT_DATABASE_PATH = REPO_ROOT / "data" / "jetfield.sqlite3"
"""Where the store lives when ``DATABASE_URL`` is not set."""

WRITE_OPTION = "jetfield_write"
"""Execution option marking a connection whose transaction will write."""

SQLITE_PRAGMAS = (
    ("journal_mode", "WAL"),
    ("synchronous", "FULL"),
    ("foreign_keys", "ON"),
    ("busy_timeout", "30000"),
)
"""PRAGMAs run on every new SQLite connection, in this order."""


def database_url(configured: str | None) -> str:
    """The URL to open: ``configured`` or SQLite at :data:`DEFAULT_DATABASE_PATH`.

    A ``postgresql://`` URL is given the psycopg 3 driver (``postgresql+psycopg://``),
    the one the ``postgres`` extra installs.
    """
    if not configured:
        return f"sqlite:///{DEFAULT_DATABASE_PATH}"
    url = make_url(configured)
    if url.drivername in ("postgresql", "postgres"):
        url = url.set(drivername="postgresql+psycopg")
    return url.render_as_string(hide_password=False)


def _sqlite_connect(dbapi_connection, _record) -> None:
    # Let SQLAlchemy's "begin" hook below emit BEGIN itself (pysqlite's own implicit
    # transactions would start them at the first DML, after our reads).
    dbapi_connection.isolation_level = None
    cursor = dbapi_connection.cursor()
    try:
        for name, value in SQLITE_PRAGMAS:
            cursor.execute(f"PRAGMA {name}={value}")
    finally:
        cursor.close()


def _sqlite_begin(connection) -> None:
    write = connection.get_execution_options().get(WRITE_OPTION, False)
    connection.exec_driver_sql("BEGIN IMMEDIATE" if write else "BEGIN")


def make_engine(url: str) -> Engine:
    """Create the engine for ``url`` (see :func:`database_url`).

    Parameters
    ----------
    url : str
        SQLAlchemy URL.  For a SQLite file the parent folder is created.

    Raises
    ------
    ValueError
        When ``url`` is not a SQLite or PostgreSQL URL, naming it.
    """
    parsed = make_url(url)
    backend = parsed.get_backend_name()
    if backend == "sqlite":
        if parsed.database and parsed.database != ":memory:":
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        engine = create_engine(parsed, connect_args={"timeout": 30.0})
        event.listen(engine, "connect", _sqlite_connect)
        event.listen(engine, "begin", _sqlite_begin)
        return engine
    if backend == "postgresql":
        return create_engine(parsed, pool_pre_ping=True)
    raise ValueError(
        f"database_url must be a sqlite:// or postgresql:// URL, got {parsed.render_as_string()!r}"
    )
