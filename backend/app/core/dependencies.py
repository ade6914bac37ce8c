"""What the routes are given, as ``Annotated`` aliases: settings, preset store, jobs, field cache,
and the authority a request shows to change a preset (:class:`EditAuthority`).

The job manager and the field cache are process-wide, created on first use (tests override
``get_job_manager`` and ``get_field_cache``). The preset store is one per app, opened on the
first preset request, not at startup, so that an app built for tests of other resources never
creates the default database file; opening runs the Alembic migrations, so a new database gets
its schema then, and :func:`store_lifespan` disposes of the engine when the app shuts down.
"""

import atexit
import os
import tempfile
import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Annotated

from fastapi import Depends, FastAPI, HTTPException, Request, status
from fastapi.security import HTTPBearer

from app.core.settings import Settings, get_settings
from app.field_cache import FieldCache
from app.field_cache.cache import DEFAULT_MAX_BYTES, DEFAULT_TTL_SECONDS
from app.jobs import JobManager
from app.store import PresetRepository, open_store, token_matches, well_formed

JOBS_DIR_ENV = "JETFIELD_JOBS_DIR"
MAX_JOBS_ENV = "JETFIELD_JOBS_MAX"
DEFAULT_MAX_JOBS = 16
FIELDS_DIR_ENV = "JETFIELD_FIELDS_DIR"
FIELDS_MAX_BYTES_ENV = "JETFIELD_FIELDS_MAX_BYTES"
FIELDS_TTL_ENV = "JETFIELD_FIELDS_TTL_SECONDS"

SettingsDep = Annotated[Settings, Depends(get_settings)]


def app_settings(app: FastAPI) -> Settings:
    """The settings the app was built with (``create_app`` installs them as an override)."""
    return app.dependency_overrides.get(get_settings, get_settings)()


# --------------------------------------------------------------------------- preset store

_OPEN_LOCK = threading.Lock()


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


# --------------------------------------------------------------------------- edit authority


@dataclass(frozen=True)
class EditAuthority:
    """What a request shows to change a preset: today the preset's edit token, as a bearer token.

    Every write route depends on :func:`edit_authority` and the preset service asks
    :meth:`permits` with the owner the store keeps. Real authentication fits here: a user
    named by a trusted reverse proxy's header, or an account's session, would be read by
    :func:`edit_authority` and compared by :meth:`permits` with an owner column, without
    changing a route.
    """

    edit_token: str

    def permits(self, owner_token_hash: str | None) -> bool:
        """Whether this authority may change a preset whose edit token hashes to this."""
        return token_matches(self.edit_token, owner_token_hash)


#: Documents the bearer scheme in the OpenAPI document; :func:`edit_authority` reads the header.
_EDIT_TOKEN_SCHEME = HTTPBearer(
    scheme_name="editToken",
    description="The preset's edit token, answered once by POST /api/presets and /duplicate.",
    auto_error=False,
)
_CHALLENGE = {"WWW-Authenticate": "Bearer"}


def _unauthorized(message: str) -> HTTPException:
    return HTTPException(status.HTTP_401_UNAUTHORIZED, detail=message, headers=_CHALLENGE)


def edit_authority(
    request: Request, _: Annotated[object, Depends(_EDIT_TOKEN_SCHEME)]
) -> EditAuthority:
    """Dependency: the request's :class:`EditAuthority`; 401 when it shows none or a malformed one.

    Whether the authority fits the preset (403 otherwise) is for the service to say: it is the
    one that reads the preset.
    """
    header = request.headers.get("authorization")
    if header is None or not header.strip():
        raise _unauthorized(
            "changing a preset needs its edit token: send Authorization: Bearer <editToken>"
        )
    scheme, _, token = header.strip().partition(" ")
    if scheme.lower() != "bearer" or not token.strip():
        raise _unauthorized("the Authorization header must be Bearer <editToken>")
    if not well_formed(token.strip()):
        raise _unauthorized("the edit token is malformed: 16 to 128 URL-safe characters expected")
    return EditAuthority(edit_token=token.strip())


EditAuthorityDep = Annotated[EditAuthority, Depends(edit_authority)]


# --------------------------------------------------------------------------- background jobs


def _process_folder(env: str, kind: str) -> Path:
    """``$env`` or a per-process temp folder ``jetfield-<kind>-<pid>``."""
    default = Path(tempfile.gettempdir()) / f"jetfield-{kind}-{os.getpid()}"
    return Path(os.environ.get(env) or default)


@lru_cache(maxsize=1)
def get_job_manager() -> JobManager:
    """Files under ``$JETFIELD_JOBS_DIR`` or a per-process temp folder, removed at exit."""
    max_jobs = int(os.environ.get(MAX_JOBS_ENV) or DEFAULT_MAX_JOBS)
    manager = JobManager(_process_folder(JOBS_DIR_ENV, "jobs"), max_jobs=max_jobs, workers=1)
    atexit.register(manager.shutdown)
    return manager


JobManagerDep = Annotated[JobManager, Depends(get_job_manager)]


# --------------------------------------------------------------------------- imported fields


@lru_cache(maxsize=1)
def get_field_cache() -> FieldCache:
    """Fields under ``$JETFIELD_FIELDS_DIR`` or a per-process temp folder, removed at exit."""
    cache = FieldCache(
        _process_folder(FIELDS_DIR_ENV, "fields"),
        max_bytes=int(os.environ.get(FIELDS_MAX_BYTES_ENV) or DEFAULT_MAX_BYTES),
        ttl_seconds=float(os.environ.get(FIELDS_TTL_ENV) or DEFAULT_TTL_SECONDS),
    )
    atexit.register(cache.shutdown)
    return cache


FieldCacheDep = Annotated[FieldCache, Depends(get_field_cache)]
