"""What a JSON value the server takes may hold: how deeply it nests, what text, how large.

``json`` parses a thousand levels, but ``copy.deepcopy``, pydantic's serializer (255 levels)
and the scene checks recurse once per level: a scene nested a few hundred levels deep would
fail past them, after a preset holding it was stored. And ``json`` reads ``"\\ud800"`` (a lone
surrogate) into a string no UTF-8 can hold: storing or answering it fails. So the scene fields
of HTTP bodies and session messages are :data:`JsonObject`, checked first by a walk that keeps
its own stack (:func:`first_refused`), and the free text fields are :data:`UnicodeText`; when
``json`` itself gives up (:class:`RecursionError`), the raw text is scanned instead
(:func:`first_too_deep_in_text`).

Depth counts containers: the value itself is level 1, a list or object inside it level 2.
A body carrying a scene is limited in size too (:func:`scene_body_limit`): as large as a
preset's scene may be, plus room for the request's other fields.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from typing import Annotated, Any

from pydantic import AfterValidator
from pydantic_core import PydanticCustomError

from app.core.settings import Settings

__all__ = [
    "JSON_NOT_TEXT",
    "JSON_TOO_DEEP",
    "MAX_DEPTH",
    "JsonObject",
    "UnicodeText",
    "depth_message",
    "first_refused",
    "first_too_deep_in_text",
    "is_text",
    "refusal_message",
    "scene_body_limit",
]

#: Deepest nesting taken anywhere; real scenes nest about 5 levels, ``meta`` a few more.
MAX_DEPTH = 64
#: The pydantic error types of a value nested too deeply and of text that is not Unicode (their
#: ``ctx`` holds the ``pointer`` of the refused part below the field).
JSON_TOO_DEEP = "json_too_deep"
JSON_NOT_TEXT = "json_not_text"
NOT_TEXT = "not Unicode text (a lone surrogate, \\ud800 to \\udfff)"
#: Room in a scene's request body for everything besides the scene.
BODY_OVERHEAD_BYTES = 64 * 1024
#: Segments of a pointer a message shows before "/...".
_SHOWN_SEGMENTS = 4
_LONE_SURROGATE = re.compile("[\ud800-\udfff]")
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{},:]', re.DOTALL)


def _children(value: dict | list) -> Iterator[tuple[Any, Any]]:
    return iter(value.items()) if isinstance(value, dict) else enumerate(value)


def is_text(value: str) -> bool:
    """True unless ``value`` holds a lone surrogate (no UTF-8 encodes it)."""
    return value.isascii() or _LONE_SURROGATE.search(value) is None


def first_refused(value: Any, limit: int = MAX_DEPTH) -> tuple[tuple, str] | None:
    """``(path parts, why)`` of the first part of ``value`` refused, in document order, or None.

    ``why`` is :data:`JSON_TOO_DEEP` for a container nested deeper than ``limit``,
    :data:`JSON_NOT_TEXT` for a string or key that is not Unicode text. The walk keeps its own
    stack, so any depth is safe.
    """
    if isinstance(value, str):
        return None if is_text(value) else ((), JSON_NOT_TEXT)
    if not isinstance(value, (dict, list)):
        return None
    path: list = []
    stack = [_children(value)]
    while stack:
        for key, child in stack[-1]:
            if isinstance(key, str) and not is_text(key):
                return (*path, key), JSON_NOT_TEXT
            if isinstance(child, str):
                if not is_text(child):
                    return (*path, key), JSON_NOT_TEXT
            elif isinstance(child, (dict, list)):
                if len(stack) == limit:
                    return (*path, key), JSON_TOO_DEEP
                path.append(key)
                stack.append(_children(child))
                break
        else:
            stack.pop()
            if path:
                path.pop()
    return None


def _key(token: str) -> Any:
    try:
        return json.loads(token)
    except ValueError:
        return token[1:-1]


def first_too_deep_in_text(text: str, limit: int = MAX_DEPTH) -> tuple | None:
    """The container too deep of :func:`first_refused`, in JSON text too deep for ``json``.

    A scan of the structural tokens, strings skipped whole; None when the text never nests
    deeper than ``limit`` (it was invalid some other way).
    """
    stack: list[list] = []  # [kind, key or index] of each open container
    last_string = None
    for match in _TOKEN.finditer(text):
        token = match.group()
        first = token[0]
        if first == '"':
            last_string = token
        elif first in "[{":
            if len(stack) == limit:
                return tuple(entry[1] for entry in stack)
            stack.append([first, 0 if first == "[" else None])
        elif first in "]}":
            if stack:
                stack.pop()
        elif first == ":" and stack and stack[-1][0] == "{" and last_string is not None:
            stack[-1][1] = _key(last_string)
        elif first == "," and stack and stack[-1][0] == "[":
            stack[-1][1] += 1
    return None


def _shown(pointer: str) -> str:
    segments = pointer.split("/")[1:]
    if len(segments) > _SHOWN_SEGMENTS:
        return "/" + "/".join(segments[:_SHOWN_SEGMENTS]) + "/..."
    return pointer


def depth_message(pointer: str, limit: int = MAX_DEPTH) -> str:
    """``"/scene/meta/a/a/...: nested deeper than 64 levels"`` for the container at ``pointer``."""
    return f"{_shown(pointer)}: nested deeper than {limit} levels"


def refusal_message(why: str, pointer: str) -> str:
    """The message of a refusal of :func:`first_refused` at ``pointer``."""
    if why == JSON_TOO_DEEP:
        return depth_message(pointer)
    return f"{_shown(pointer) or 'the value'}: {NOT_TEXT}"


def _pointer(parts: tuple) -> str:
    """The JSON pointer of ``parts``, a lone surrogate in a key written as ``\\udXXX``."""
    pointer = "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in parts)
    return pointer.encode("utf-8", "backslashreplace").decode("utf-8")


def _checked_object(value: dict[str, Any]) -> dict[str, Any]:
    refused = first_refused(value)
    if refused is not None:
        parts, why = refused
        raise PydanticCustomError(why, why, {"pointer": _pointer(parts)})
    return value


def _checked_text(value: str) -> str:
    if not is_text(value):
        raise PydanticCustomError(JSON_NOT_TEXT, JSON_NOT_TEXT, {"pointer": ""})
    return value


JsonObject = Annotated[dict[str, Any], AfterValidator(_checked_object)]
"""A free-form JSON object field (a scene document): at most :data:`MAX_DEPTH` levels, text only.

Checked before anything recursive touches it; the error's type is :data:`JSON_TOO_DEEP` or
:data:`JSON_NOT_TEXT` and its ``ctx["pointer"]`` the path of what was refused, from the field.
"""
UnicodeText = Annotated[str, AfterValidator(_checked_text)]
"""A text field that must be Unicode text (:func:`is_text`): it is stored and answered as UTF-8."""


def scene_body_limit(settings: Settings) -> int:
    """Largest body of a request carrying one scene (bytes): a preset's scene and the rest."""
    return settings.max_preset_bytes + BODY_OVERHEAD_BYTES
