"""The application factory: ``uvicorn app.main:create_app --factory``.

The composition root: settings, error handlers, one router per resource under ``/api``, the
share links and the built frontend. Routers call ``app.services``; the services use the
preset store, the field cache and the job manager that ``app.core.dependencies`` provides.
"""

from fastapi import APIRouter, FastAPI

from app.core.errors import install_error_handlers
from app.core.frontend import mount_frontend
from app.core.settings import Settings, get_settings
from app.routers import (
    exports,
    fields,
    gallery,
    health,
    jobs,
    presets,
    projections,
    session,
    streamlines,
)

API_PREFIX = "/api"


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app.

    Parameters
    ----------
    settings : Settings, optional
        Used instead of the environment (tests pass their own); by default the
        environment is read now, at app creation, not at import.
    """
    settings = settings if settings is not None else get_settings()
    app = FastAPI(
        title="Jetfield",
        summary="Divergence-free vector fields from jet particles",
        version="0.1.0",
    )
    app.dependency_overrides[get_settings] = lambda: settings
    install_error_handlers(app)

    api = APIRouter(prefix=API_PREFIX)
    api.include_router(health.router)
    api.include_router(streamlines.router)
    api.include_router(session.router)
    api.include_router(presets.router)
    api.include_router(gallery.router)
    api.include_router(exports.router)
    api.include_router(jobs.router)
    api.include_router(projections.router)
    api.include_router(fields.router)
    app.include_router(api)
    app.include_router(presets.share_router)

    mount_frontend(app, settings.frontend_dist, API_PREFIX)
    return app
