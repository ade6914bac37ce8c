"""A route class that refuses request bodies over a limit with 413, before parsing them.

FastAPI reads and parses a JSON body whole before the endpoint runs; a route of
``body_limited_route(limit)`` stops reading at ``limit(settings)`` bytes (or at once, when
``Content-Length`` says more) and answers the JSON error.
"""

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response, status
from fastapi.routing import APIRoute

from app.core.dependencies import app_settings
from app.core.errors import error_response
from app.core.settings import Settings

BODY_METHODS = ("POST", "PUT", "PATCH")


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
                declared = request.headers.get("content-length", "")
                if declared.isdigit() and int(declared) > most:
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
