"""Headers every response carries so that browsers confine the app's pages.

The policy allows only the app's own scripts and connections (the session's WebSocket on the
same origin included: ``'self'`` covers ``ws:`` and ``wss:`` of the page's host), no framing
by other sites, no MIME sniffing, no referrer sent to other sites. Inline styles are allowed:
Tweakpane injects its stylesheet as a ``<style>`` element. A response that sets its own
``Content-Security-Policy`` keeps it (the API docs add their inline script's hash).
"""

from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

CSP_DIRECTIVES = (
    ("default-src", "'self'"),
    ("script-src", "'self'"),
    ("style-src", "'self' 'unsafe-inline'"),
    ("img-src", "'self' data: blob:"),
    ("connect-src", "'self'"),
    ("object-src", "'none'"),
    ("base-uri", "'self'"),
    ("form-action", "'self'"),
    ("frame-ancestors", "'none'"),
)
CONTENT_SECURITY_POLICY = "; ".join(f"{name} {value}" for name, value in CSP_DIRECTIVES)

SECURITY_HEADERS = {
    "Content-Security-Policy": CONTENT_SECURITY_POLICY,
    "X-Content-Type-Options": "nosniff",
    # for browsers that predate frame-ancestors
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "same-origin",
}


def policy_with_scripts(*sources: str) -> str:
    """The policy with more ``script-src`` sources (e.g. an inline script's ``'sha256-...'``)."""
    return "; ".join(
        f"{name} {value}{''.join(' ' + s for s in sources) if name == 'script-src' else ''}"
        for name, value in CSP_DIRECTIVES
    )


class SecurityHeadersMiddleware:
    """Adds :data:`SECURITY_HEADERS` to every HTTP response that does not set them itself."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for name, value in SECURITY_HEADERS.items():
                    headers.setdefault(name, value)
            await send(message)

        await self.app(scope, receive, send_with_headers)
