"""The errors the app raises on purpose, and the handlers that answer every error.

Every error leaves the server as ``{"detail": {"path", "message"}}``: ``path`` is a JSON
pointer into the request (``""`` for the request as a whole). A service raises one of the
:class:`AppError` kinds below (``NotFound``, ``Invalid``, ...); one handler answers each with
its status code. A traceback never reaches the client: unexpected failures are logged
server-side and answered with a stable 500 message.
"""

import logging
from collections.abc import Sequence
from typing import Any

from fastapi import FastAPI, Request, status
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.models.errors import ErrorDetail, ErrorPublic

logger = logging.getLogger("app")

INTERNAL_ERROR_MESSAGE = "internal server error"
INVALID_JSON_MESSAGE = "request body is not valid JSON"


class AppError(Exception):
    """An error meant for the client: ``message`` about the request part at ``path``.

    Subclasses fix the status code; raise those, not this class.
    """

    status_code = status.HTTP_500_INTERNAL_SERVER_ERROR

    def __init__(self, message: str, *, path: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.path = path


class NotFound(AppError):
    """The thing asked for does not exist (or no longer does)."""

    status_code = status.HTTP_404_NOT_FOUND


class Conflict(AppError):
    """The thing exists but cannot be given in its present state."""

    status_code = status.HTTP_409_CONFLICT


class TooLarge(AppError):
    """The request (or a part of it) is over a size limit."""

    status_code = status.HTTP_413_REQUEST_ENTITY_TOO_LARGE


class Invalid(AppError):
    """The request is well-formed but its content is refused."""

    status_code = status.HTTP_422_UNPROCESSABLE_ENTITY


class Busy(AppError):
    """The server has no room for the work now; the client may try again later."""

    status_code = status.HTTP_429_TOO_MANY_REQUESTS


class Unavailable(AppError):
    """This server cannot do what was asked (a missing optional dependency)."""

    status_code = status.HTTP_503_SERVICE_UNAVAILABLE


def json_pointer(parts: Sequence[Any]) -> str:
    """Join location parts into a JSON pointer (RFC 6901 escaping of ``~`` and ``/``)."""
    escaped = (str(p).replace("~", "~0").replace("/", "~1") for p in parts)
    return "".join("/" + p for p in escaped)


def error_response(status_code: int, path: str, message: str) -> JSONResponse:
    """Build the JSON error answer."""
    body = ErrorPublic(detail=ErrorDetail(path=path, message=message))
    return JSONResponse(status_code=status_code, content=body.model_dump())


def _validation_detail(exc: RequestValidationError) -> tuple[str, str]:
    errors = exc.errors()
    if not errors:
        return "", "invalid request"
    first = errors[0]
    if first.get("type") == "json_invalid":
        return "", INVALID_JSON_MESSAGE
    loc = list(first.get("loc", ()))
    if loc and loc[0] in ("body", "query", "path", "header"):
        loc = loc[1:]
    return json_pointer(loc), str(first.get("msg", "invalid value"))


async def _on_validation_error(_: Request, exc: RequestValidationError) -> JSONResponse:
    path, message = _validation_detail(exc)
    return error_response(status.HTTP_422_UNPROCESSABLE_ENTITY, path, message)


async def _on_app_error(_: Request, exc: AppError) -> JSONResponse:
    return error_response(exc.status_code, exc.path, exc.message)


async def _on_http_error(_: Request, exc: StarletteHTTPException) -> JSONResponse:
    response = error_response(exc.status_code, "", str(exc.detail))
    if exc.headers:
        response.headers.update(exc.headers)
    return response


async def _on_unexpected_error(request: Request, exc: Exception) -> JSONResponse:
    logger.error("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return error_response(status.HTTP_500_INTERNAL_SERVER_ERROR, "", INTERNAL_ERROR_MESSAGE)


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(RequestValidationError, _on_validation_error)
    app.add_exception_handler(AppError, _on_app_error)
    app.add_exception_handler(StarletteHTTPException, _on_http_error)
    app.add_exception_handler(Exception, _on_unexpected_error)
