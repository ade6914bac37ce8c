"""Serving the built frontend (``frontend/dist``) at ``/``, and its page for other paths."""

from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from starlette.routing import Match, Mount
from starlette.types import Scope

NOT_BUILT_HTML = (
    "<!doctype html><title>Jetfield</title>"
    "<p>The frontend is not built ({dist} has no index.html). "
    "Run <code>npm start</code>, which builds it.</p>"
)


class _FrontendMount(Mount):
    """A mount at ``/`` that leaves the API's paths alone.

    A plain mount at ``/`` matches every path, which would turn the API's 405 (wrong
    method) and JSON 404 into the static files' plain 404.
    """

    def __init__(self, app: StaticFiles, api_prefix: str) -> None:
        super().__init__("/", app=app, name="frontend")
        self.api_prefix = api_prefix.rstrip("/")

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        path = scope.get("path", "")
        if path == self.api_prefix or path.startswith(self.api_prefix + "/"):
            return Match.NONE, {}
        return super().matches(scope)


def _not_built(dist: Path) -> HTMLResponse:
    return HTMLResponse(NOT_BUILT_HTML.format(dist=dist), status_code=503)


def editor_page(dist: Path) -> HTMLResponse:
    """The editor's ``index.html`` (it reads what to open from its URL), or the 503 page."""
    index = dist / "index.html"
    if not index.is_file():
        return _not_built(dist)
    return HTMLResponse(index.read_text(encoding="utf-8"), headers={"Cache-Control": "no-cache"})


def mount_frontend(app: FastAPI, dist: Path, api_prefix: str) -> None:
    """Serve ``dist`` at ``/`` (``index.html`` for ``/``), or a 503 page saying how to build it.

    Paths under ``api_prefix`` never reach the static files.
    """
    if (dist / "index.html").is_file():
        app.router.routes.append(_FrontendMount(StaticFiles(directory=dist, html=True), api_prefix))
        return

    @app.get("/", include_in_schema=False)
    async def frontend_not_built() -> HTMLResponse:
        return _not_built(dist)
