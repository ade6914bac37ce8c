"""Answer only requests that name this server in ``Host`` (no DNS rebinding).

A page on ``http://attacker.example`` whose name the attacker re-points at 127.0.0.1 reaches a
local server with ``Host: attacker.example``: refusing unknown names keeps such pages out.
Starlette's ``TrustedHostMiddleware`` would do, but it cuts ``[::1]:8000`` at the first colon;
this one reads bracketed IPv6 names, answers the app's JSON error and closes WebSockets.
"""

import logging
from collections.abc import Iterable

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket

from app.core.errors import error_response

logger = logging.getLogger("app.security")

#: WebSocket close code of a refused handshake (sent before accept: the client sees HTTP 403).
POLICY_VIOLATION = 1008


def host_name(header: str) -> str:
    """The name in a ``Host`` header: no port, no brackets around IPv6, lower case."""
    value = header.strip().lower()
    if value.startswith("["):
        return value[1 : value.find("]")] if "]" in value else ""
    return value.rsplit(":", 1)[0].rstrip(".") if value.count(":") <= 1 else value


class HostPolicy:
    """Which names are allowed: exact ones, ``*.example.com`` suffixes, or ``*`` for any."""

    def __init__(self, names: Iterable[str]) -> None:
        names = [n.strip().lower() for n in names if n.strip()]
        self.any = "*" in names
        self.suffixes = tuple(n[1:] for n in names if n.startswith("*."))
        self.exact = frozenset(n for n in names if not n.startswith("*"))

    def allows(self, name: str) -> bool:
        return self.any or name in self.exact or (bool(name) and name.endswith(self.suffixes))


class AllowedHostsMiddleware:
    """Refuses HTTP requests (400, path ``/headers/host``) and WebSockets (close 1008)."""

    def __init__(self, app: ASGIApp, names: Iterable[str]) -> None:
        self.app = app
        self.policy = HostPolicy(names)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket") or self.policy.any:
            await self.app(scope, receive, send)
            return
        header = Headers(scope=scope).get("host", "")
        if self.policy.allows(host_name(header)):
            await self.app(scope, receive, send)
            return
        reason = (
            f"this server does not answer to the host {header!r}; "
            "add the name to JETFIELD_ALLOWED_HOSTS to serve it"
        )
        logger.warning("refused a %s request for %s: %s", scope["type"], scope["path"], reason)
        if scope["type"] == "websocket":
            await WebSocket(scope, receive, send).close(POLICY_VIOLATION, "host not allowed")
            return
        await error_response(400, "/headers/host", reason)(scope, receive, send)
