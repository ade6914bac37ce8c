"""The interactive API docs at ``/docs`` (Swagger UI), from the app's own files.

Swagger UI's script and stylesheet come from the ``swagger-ui-dist`` npm package, copied
into the frontend build (``frontend/dist/vendor/swagger-ui/``, by the Vite build): the page
works without internet and under the Content-Security-Policy, whose ``script-src`` gains the
hash of the page's one inline script (FastAPI's Swagger UI set-up). ReDoc is not offered: it has no
package of the same family to copy, and its standalone bundle loads fonts from Google.
"""

import base64
import hashlib
import re

from fastapi import FastAPI
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse

from app.core.security_headers import policy_with_scripts

DOCS_URL = "/docs"
#: Where the Vite build puts Swagger UI's files inside ``frontend/dist``.
ASSETS_URL = "/vendor/swagger-ui"
INLINE_SCRIPT = re.compile(r"<script>(.*?)</script>", re.DOTALL)


def _script_hashes(html: str) -> list[str]:
    """CSP sources (``'sha256-...'``) of every inline script of ``html``."""
    return [
        "'sha256-" + base64.b64encode(hashlib.sha256(s.encode()).digest()).decode() + "'"
        for s in INLINE_SCRIPT.findall(html)
    ]


def docs_page(app: FastAPI) -> HTMLResponse:
    """Swagger UI over the app's OpenAPI document, its inline set-up allowed by hash."""
    page = get_swagger_ui_html(
        openapi_url=app.openapi_url or "/openapi.json",
        title=f"{app.title} API",
        swagger_js_url=f"{ASSETS_URL}/swagger-ui-bundle.js",
        swagger_css_url=f"{ASSETS_URL}/swagger-ui.css",
        swagger_favicon_url="/favicon.svg",
        # no badge from the public validator service
        swagger_ui_parameters={"validatorUrl": None},
    )
    html = page.body.decode()
    policy = policy_with_scripts(*_script_hashes(html))
    return HTMLResponse(html, headers={"Content-Security-Policy": policy})


def mount_api_docs(app: FastAPI) -> None:
    """Serve the docs page at :data:`DOCS_URL` (the app is built with ``docs_url=None``)."""

    @app.get(DOCS_URL, include_in_schema=False)
    async def api_docs() -> HTMLResponse:
        return docs_page(app)
