"""The application factory: ``uvicorn app.main:create_app --factory``.

The composition root: settings, error handlers, one router per resource under ``/api``, the
share links, the API docs and the built frontend, behind the middleware that checks the
``Host`` and the WebSocket ``Origin`` and adds the security headers. Routers call
``app.services``; the services use the preset store, the field cache and the job manager that
``app.core.dependencies`` provides.
"""

from fastapi import APIRouter, FastAPI
from starlette.types import ASGIApp

from app.core.allowed_hosts import AllowedHostsMiddleware
from app.core.api_docs import mount_api_docs
from app.core.errors import install_error_handlers
from app.core.frontend import mount_frontend
from app.core.request_client import RequestClientMiddleware
from app.core.security_headers import SecurityHeadersMiddleware
from app.core.settings import Settings, get_settings
from app.core.websocket_origin import WebSocketOriginMiddleware
from app.routers import (
    deformations,
    dynamics,
    exports,
    fields,
    gallery,
    health,
    jetz,
    jobs,
    presets,
    projections,
    sequence_projections,
    session,
    streamlines,
)

API_PREFIX = "/api"


class JetfieldApp(FastAPI):
    """FastAPI with the security headers outermost.

    Outside Starlette's own error middleware too, so that a 500 carries them as well.
    """

    def build_middleware_stack(self) -> ASGIApp:
        return SecurityHeadersMiddleware(super().build_middleware_stack())


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app.

    Parameters
    ----------
    settings : Settings, optional
        Used instead of the environment (tests pass their own); by default the
        environment is read now, at app creation, not at import.
    """
    settings = settings if settings is not None else get_settings()
    app = JetfieldApp(
        title="Jetfield",
        summary="Divergence-free vector fields from jet particles",
        version="0.1.0",
        docs_url=None,  # mount_api_docs serves it from the app's own files
        redoc_url=None,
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
    api.include_router(dynamics.router)
    api.include_router(jobs.router)
    api.include_router(projections.router)
    api.include_router(sequence_projections.router)
    api.include_router(fields.router)
    api.include_router(deformations.router)
    api.include_router(jetz.router)
    app.include_router(api)
    app.include_router(presets.share_router)

    mount_api_docs(app)
    mount_frontend(app, settings.frontend_dist, API_PREFIX)
    # the last added runs first: the Host is checked before anything else
    app.add_middleware(RequestClientMiddleware)
    app.add_middleware(WebSocketOriginMiddleware, allowed_origins=settings.allowed_origins)
    app.add_middleware(AllowedHostsMiddleware, names=settings.trusted_hosts)
    return app
