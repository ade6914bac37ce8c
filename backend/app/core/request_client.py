"""Who is asking: the client of the request being served, for limits per client.

A middleware notes the request's client host in a context variable; code that runs for the
request (in its task or in the thread pool, which copies the context) reads it with
:func:`current_client`. The job manager counts each client's jobs with it.
"""

from contextvars import ContextVar

from starlette.types import ASGIApp, Receive, Scope, Send

_CLIENT: ContextVar[str | None] = ContextVar("request_client", default=None)


def current_client() -> str | None:
    """The host of the request being served (None outside a request, or when unknown)."""
    return _CLIENT.get()


class RequestClientMiddleware:
    """Sets :func:`current_client` to the request's client host for the request's duration."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        client = scope.get("client")
        token = _CLIENT.set(client[0] if client else None)
        try:
            await self.app(scope, receive, send)
        finally:
            _CLIENT.reset(token)
