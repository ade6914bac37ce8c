"""How deeply a JSON value the server takes may nest, checked without recursion.

``json`` parses a thousand levels, but ``copy.deepcopy``, pydantic's serializer (255 levels)
and the scene checks recurse once per level: a scene nested a few hundred levels deep failed
past them, once a save had been committed. So every JSON value the server takes is checked
here first, by walks that keep their own stack: the scene fields of the HTTP bodies
(:data:`JsonObject`), session messages (:func:`first_too_deep`) and, when ``json`` itself
gave up (:class:`RecursionError`), the raw text (:func:`first_too_deep_in_text`).

Depth counts containers: the value itself is level 1, a list or object inside it level 2.
A body carrying a scene is also limited in size (:func:`scene_body_limit`): as large as a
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
    "JSON_TOO_DEEP",
    "MAX_DEPTH",
    "JsonObject",
    "depth_message",
    "first_too_deep",
    "first_too_deep_in_text",
    "scene_body_limit",
]

#: Deepest nesting taken anywhere; real scenes nest about 5 levels, ``meta`` a few more.
MAX_DEPTH = 64
#: The pydantic error type of a value nested too deeply (its ``ctx`` holds the ``pointer``).
JSON_TOO_DEEP = "json_too_deep"
#: Room in a scene's request body for everything besides the scene.
BODY_OVERHEAD_BYTES = 64 * 1024
#: Segments of a pointer a message shows before "/...".
_SHOWN_SEGMENTS = 4
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{},:]', re.DOTALL)


def _children(value: dict | list) -> Iterator[tuple[Any, Any]]:
    return iter(value.items()) if isinstance(value, dict) else enumerate(value)


def first_too_deep(value: Any, limit: int = MAX_DEPTH) -> tuple | None:
    """Path parts (keys, indices) of the first container nested deeper than ``limit``, or None.

    "First" in document order; the walk keeps its own stack, so any depth is safe.
    """
    if not isinstance(value, (dict, list)):
        return None
    path: list = []
    stack = [_children(value)]
    while stack:
        for key, child in stack[-1]:
            if isinstance(child, (dict, list)):
                if len(stack) == limit:
                    return (*path, key)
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
    """Like :func:`first_too_deep` on JSON text ``json`` could not parse (too deep for it).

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


def depth_message(pointer: str, limit: int = MAX_DEPTH) -> str:
    """``"/scene/meta/a/a/...: nested deeper than 64 levels"`` for the container at ``pointer``."""
    segments = pointer.split("/")[1:]
    shown = pointer
    if len(segments) > _SHOWN_SEGMENTS:
        shown = "/" + "/".join(segments[:_SHOWN_SEGMENTS]) + "/..."
    return f"{shown}: nested deeper than {limit} levels"


def _pointer(parts: tuple) -> str:
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in parts)


def _not_too_deep(value: dict[str, Any]) -> dict[str, Any]:
    parts = first_too_deep(value)
    if parts is not None:
        raise PydanticCustomError(
            JSON_TOO_DEEP,
            "nested deeper than {limit} levels",
            {"pointer": _pointer(parts), "limit": MAX_DEPTH},
        )
    return value


JsonObject = Annotated[dict[str, Any], AfterValidator(_not_too_deep)]
"""A free-form JSON object field (a scene document) nested at most :data:`MAX_DEPTH` levels.

Checked before anything recursive touches it; the error's ``ctx["pointer"]`` is the path of
the first container too deep, from the field.
"""


def scene_body_limit(settings: Settings) -> int:
    """Largest body of a request carrying one scene (bytes): a preset's scene and the rest."""
    return settings.max_preset_bytes + BODY_OVERHEAD_BYTES
