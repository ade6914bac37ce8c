"""Open WebSockets only for pages of this server (or of origins allowed on purpose).

Browsers send ``Origin`` on every WebSocket handshake and do not apply the same-origin policy
to WebSockets, so any page the user visits could otherwise open the live session. A handshake
without ``Origin`` comes from a program (the bench, a script), not from a page: it is allowed.
"""

import logging
from collections.abc import Iterable
from urllib.parse import urlsplit

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket

from app.core.allowed_hosts import POLICY_VIOLATION

logger = logging.getLogger("app.security")

DEFAULT_PORTS = {"http": 80, "https": 443, "ws": 80, "wss": 443}


def normal_origin(origin: str) -> str | None:
    """``scheme://host[:port]`` in lower case without a default port, or None if not a URL."""
    try:
        parts = urlsplit(origin.strip().lower())
        port = parts.port
    except ValueError:
        return None
    if parts.scheme not in DEFAULT_PORTS or not parts.hostname:
        return None
    host = f"[{parts.hostname}]" if ":" in parts.hostname else parts.hostname
    suffix = "" if port in (None, DEFAULT_PORTS[parts.scheme]) else f":{port}"
    return f"{parts.scheme}://{host}{suffix}"


def origin_problem(headers: Headers, allowed: frozenset[str]) -> str | None:
    """Why the handshake's ``Origin`` may not open a WebSocket here, or None when it may.

    Allowed: no ``Origin``; an origin whose host and port are the request's ``Host`` (either
    scheme: a proxy may end TLS); an origin in ``allowed`` (normalised).
    """
    origin = headers.get("origin")
    if origin is None:
        return None
    normal = normal_origin(origin)
    if normal is not None:
        if normal in allowed:
            return None
        host = headers.get("host", "").strip().lower()
        if any(normal == normal_origin(f"{scheme}://{host}") for scheme in ("http", "https")):
            return None
    return f"the page's origin {origin!r} may not open a WebSocket on {headers.get('host')!r}"


class WebSocketOriginMiddleware:
    """Closes a WebSocket handshake from a foreign ``Origin`` before accepting it (code 1008)."""

    def __init__(self, app: ASGIApp, allowed_origins: Iterable[str]) -> None:
        self.app = app
        self.allowed = frozenset(
            n for n in (normal_origin(o) for o in allowed_origins) if n is not None
        )

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        problem = (
            origin_problem(Headers(scope=scope), self.allowed)
            if scope["type"] == "websocket"
            else None
        )
        if problem is None:
            await self.app(scope, receive, send)
            return
        logger.warning("refused a WebSocket on %s: %s", scope["path"], problem)
        await WebSocket(scope, receive, send).close(POLICY_VIOLATION, "origin not allowed")
