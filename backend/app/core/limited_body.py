"""Request bodies read within a limit: refused with 413 on ``Content-Length`` before reading,
and as soon as the running count passes the limit (a chunked body has no length).

FastAPI reads and parses a JSON body whole before the endpoint runs; a route of
``body_limited_route(limit)`` stops reading at ``limit(settings)`` bytes (or at once, when
``Content-Length`` says more) and answers the JSON error. A file uploaded as the raw body
(``read_upload``) is spooled to a temporary file while it arrives, so a body refused at the
limit never sat in memory.
"""

import tempfile
from collections.abc import Callable, Coroutine
from typing import Any

import anyio
from fastapi import Request, Response, status
from fastapi.routing import APIRoute

from app.core.dependencies import app_settings
from app.core.errors import TooLarge, error_response
from app.core.settings import Settings

BODY_METHODS = ("POST", "PUT", "PATCH")
#: An upload up to this size stays in memory while it arrives; a larger one goes to disk.
SPOOL_IN_MEMORY_BYTES = 1024 * 1024


def declared_length(request: Request) -> int | None:
    """The body's ``Content-Length``, when the request gives a usable one."""
    declared = request.headers.get("content-length", "")
    return int(declared) if declared.isdigit() else None


async def read_upload(request: Request, limit: int, what: str = "the request body") -> bytes:
    """The raw body, at most ``limit`` bytes; :class:`TooLarge` naming the limit otherwise.

    Refused on ``Content-Length`` before anything is read, else when the bytes received pass
    ``limit``; the body is spooled to a temporary file meanwhile and read back at the end.
    """
    declared = declared_length(request)
    if declared is not None and declared > limit:
        raise TooLarge(f"{what} may be at most {limit:,} bytes; Content-Length says {declared:,}")
    with tempfile.SpooledTemporaryFile(max_size=SPOOL_IN_MEMORY_BYTES) as spool:
        received = 0
        async for chunk in request.stream():
            received += len(chunk)
            if received > limit:
                raise TooLarge(f"{what} may be at most {limit:,} bytes; more arrived")
            spool.write(chunk)
        spool.seek(0)
        return await anyio.to_thread.run_sync(spool.read)


def body_limited_route(limit: Callable[[Settings], int]) -> type[APIRoute]:
    """A route class reading at most ``limit(settings)`` bytes of a POST, PUT or PATCH body."""

    class LimitedBodyRoute(APIRoute):
        def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
            handler = super().get_route_handler()

            async def limited(request: Request) -> Response:
                if request.method not in BODY_METHODS:
                    return await handler(request)
                most = limit(app_settings(request.app))
                too_large = f"the request body may be at most {most} bytes"
                declared = declared_length(request)
                if declared is not None and declared > most:
                    return error_response(status.HTTP_413_REQUEST_ENTITY_TOO_LARGE, "", too_large)
                body = bytearray()
                async for chunk in request.stream():
                    body += chunk
                    if len(body) > most:
                        return error_response(
                            status.HTTP_413_REQUEST_ENTITY_TOO_LARGE, "", too_large
                        )
                data = bytes(body)

                async def receive() -> dict[str, Any]:
                    return {"type": "http.request", "body": data, "more_body": False}

                return await handler(Request(request.scope, receive))

            return limited

    return LimitedBodyRoute
