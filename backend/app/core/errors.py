"""The errors the app raises on purpose, and the handlers that answer every error.

Every error leaves the server as ``{"detail": {"path", "message"}}``: ``path`` is a JSON
pointer into the request (``""`` for the request as a whole). A service raises one of the
:class:`AppError` kinds below (``NotFound``, ``Invalid``, ...); one handler answers each with
its status code. A traceback never reaches the client: unexpected failures are logged
server-side and answered with a stable 500 message. A request body that is not JSON at all
(not UTF-8, nested too deeply to parse) is a 422 like any other invalid body, and the OpenAPI
document describes every 422 with this same body (:class:`app.models.errors.ErrorPublic`).
"""

import logging
from collections.abc import Sequence
from typing import Any

from fastapi import FastAPI, Request, status
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.core.json_limits import (
    JSON_NOT_TEXT,
    JSON_TOO_DEEP,
    MAX_DEPTH,
    depth_message,
    first_too_deep_in_text,
    refusal_message,
)
from app.models.errors import ErrorDetail, ErrorPublic

logger = logging.getLogger("app")

INTERNAL_ERROR_MESSAGE = "internal server error"
INVALID_JSON_MESSAGE = "request body is not valid JSON"
#: The first part of a FastAPI validation error's location: where in the request it is.
REQUEST_PARTS = ("body", "query", "path", "header")
#: What FastAPI raises (a 400, caused by the decoding error) when it cannot read a JSON body.
_BODY_PARSE_ERRORS = (UnicodeDecodeError, RecursionError, ValueError)
_ERROR_SCHEMA_REF = "#/components/schemas/ErrorPublic"
_FASTAPI_422_SCHEMAS = ("HTTPValidationError", "ValidationError")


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


def _as_text(value: str) -> str:
    """``value`` with a lone surrogate (echoed from the request) written as ``\\udXXX``."""
    return value.encode("utf-8", "backslashreplace").decode("utf-8")


def error_response(status_code: int, path: str, message: str) -> JSONResponse:
    """Build the JSON error answer (UTF-8 text, whatever the request held)."""
    body = ErrorPublic(detail=ErrorDetail(path=_as_text(path), message=_as_text(message)))
    return JSONResponse(status_code=status_code, content=body.model_dump())


def validation_problem(
    errors: Sequence[Any], sources: Sequence[str] = REQUEST_PARTS
) -> tuple[str, str]:
    """``(path, message)`` of the first of pydantic's ``errors``: the JSON pointer and why.

    A location starting with one of ``sources`` (FastAPI's request parts) drops it; the part of
    a :data:`app.core.json_limits.JsonObject` refused (too deep, not text) is pointed at below
    the field.
    """
    if not errors:
        return "", "invalid request"
    first = errors[0]
    if first.get("type") == "json_invalid":
        return "", INVALID_JSON_MESSAGE
    loc = list(first.get("loc", ()))
    if loc and loc[0] in sources:
        loc = loc[1:]
    if first.get("type") in (JSON_TOO_DEEP, JSON_NOT_TEXT):
        path = json_pointer(loc) + first["ctx"]["pointer"]
        return path, refusal_message(first["type"], path)
    return json_pointer(loc), str(first.get("msg", "invalid value"))


async def _on_validation_error(_: Request, exc: RequestValidationError) -> JSONResponse:
    path, message = validation_problem(exc.errors())
    return error_response(status.HTTP_422_UNPROCESSABLE_ENTITY, path, message)


async def _body_parse_problem(request: Request, cause: BaseException) -> tuple[str, str]:
    """``(path, message)`` for a JSON body FastAPI could not read (``cause``: why)."""
    if isinstance(cause, UnicodeDecodeError):
        return "", f"request body is not valid UTF-8 (invalid byte at offset {cause.start})"
    if isinstance(cause, RecursionError):
        try:
            body = await request.body()
        except RuntimeError:  # a route that read the body itself handed on a copy of it
            body = b""
        parts = first_too_deep_in_text(body.decode("utf-8", errors="replace"))
        if parts is None:
            return "", f"request body is nested deeper than {MAX_DEPTH} levels"
        path = json_pointer(parts)
        return path, depth_message(path)
    reason = str(cause).split(";")[0]  # e.g. an integer of more digits than Python converts
    return "", f"{INVALID_JSON_MESSAGE}: {reason}"


async def _on_app_error(_: Request, exc: AppError) -> JSONResponse:
    return error_response(exc.status_code, exc.path, exc.message)


async def _on_http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
    cause = exc.__cause__
    if exc.status_code == status.HTTP_400_BAD_REQUEST and isinstance(cause, _BODY_PARSE_ERRORS):
        path, message = await _body_parse_problem(request, cause)
        return error_response(status.HTTP_422_UNPROCESSABLE_ENTITY, path, message)
    response = error_response(exc.status_code, "", str(exc.detail))
    if exc.headers:
        response.headers.update(exc.headers)
    return response


async def _on_unexpected_error(request: Request, exc: Exception) -> JSONResponse:
    logger.error("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return error_response(status.HTTP_500_INTERNAL_SERVER_ERROR, "", INTERNAL_ERROR_MESSAGE)


def _describe_422_as_error_public(document: dict[str, Any]) -> None:
    """Make every operation's 422 (FastAPI describes its own default) the app's error body."""
    for operations in document.get("paths", {}).values():
        for operation in operations.values():
            response = operation.get("responses", {}).get("422")
            content = (response or {}).get("content", {}).get("application/json", {})
            if content.get("schema", {}).get("$ref", "").endswith("/HTTPValidationError"):
                content["schema"] = {"$ref": _ERROR_SCHEMA_REF}
    schemas = document.setdefault("components", {}).setdefault("schemas", {})
    error_public = ErrorPublic.model_json_schema(ref_template="#/components/schemas/{model}")
    for name, schema in {**error_public.pop("$defs", {}), "ErrorPublic": error_public}.items():
        schemas.setdefault(name, schema)
    for name in _FASTAPI_422_SCHEMAS:
        schemas.pop(name, None)


def _document_error_body(app: FastAPI) -> None:
    """Wrap ``app.openapi`` so that the document it builds (once) says what the handlers send."""
    build = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            _describe_422_as_error_public(build())
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers on ``app`` and describe their 422 body in its OpenAPI document."""
    app.add_exception_handler(RequestValidationError, _on_validation_error)
    app.add_exception_handler(AppError, _on_app_error)
    app.add_exception_handler(StarletteHTTPException, _on_http_error)
    app.add_exception_handler(Exception, _on_unexpected_error)
    _document_error_body(app)
