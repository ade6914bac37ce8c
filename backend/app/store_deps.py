"""The preset store as a dependency: one repository per app, opened on first use.

Opened lazily (first preset request), not at startup, so that an app built for tests
of other resources never creates the default database file.  Opening runs the
Alembic migrations, so a new database gets its schema then.  :func:`store_lifespan`
disposes of the engine when the app shuts down.
"""

import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Annotated

from fastapi import Depends, FastAPI, Request

from app.deps import SettingsDep
from app.settings import Settings, get_settings
from app.store import PresetRepository, open_store

_OPEN_LOCK = threading.Lock()


def app_settings(app: FastAPI) -> Settings:
    """The settings the app was built with (``create_app`` installs them as an override)."""
    return app.dependency_overrides.get(get_settings, get_settings)()


def store_for(app: FastAPI, settings: Settings) -> PresetRepository:
    """The app's repository, opening (and migrating) the database on the first call."""
    store = getattr(app.state, "preset_store", None)
    if store is None:
        with _OPEN_LOCK:
            store = getattr(app.state, "preset_store", None)
            if store is None:
                store = open_store(settings.database_url)
                app.state.preset_store = store
    return store


def get_store(request: Request, settings: SettingsDep) -> PresetRepository:
    """Dependency: the app's :class:`PresetRepository`."""
    return store_for(request.app, settings)


StoreDep = Annotated[PresetRepository, Depends(get_store)]


@asynccontextmanager
async def store_lifespan(app: FastAPI) -> AsyncIterator[None]:
    """Close the store's connections at shutdown (if it was opened)."""
    yield
    store = getattr(app.state, "preset_store", None)
    if store is not None:
        store.dispose()
        app.state.preset_store = None
