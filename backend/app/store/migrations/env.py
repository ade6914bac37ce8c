"""Alembic environment: run on the connection the caller passes, or on ``-x url=...``."""

from alembic import context
from sqlalchemy import create_engine

from app.store.tables import metadata

config = context.config


def _run(connection) -> None:
    context.configure(
        connection=connection,
        target_metadata=metadata,
        render_as_batch=connection.dialect.name == "sqlite",
    )
    with context.begin_transaction():
        context.run_migrations()


connection = config.attributes.get("connection")
if connection is not None:
    _run(connection)
else:
    url = context.get_x_argument(as_dictionary=True).get("url")
    if not url:
        raise SystemExit("pass the database with -x url=<sqlalchemy url>")
    with create_engine(url).connect() as own_connection:
        _run(own_connection)
        own_connection.commit()
