"""Helpers of the input tests: values and texts nested many levels deep."""

import json

from .presets_helpers import make_scene


def nested(levels: int, leaf: object = 1) -> object:
    """``levels`` objects one inside the other: ``{"a": {"a": ... leaf}}``."""
    value = leaf
    for _ in range(levels):
        value = {"a": value}
    return value


def nested_text(levels: int, leaf: str = "1") -> str:
    """The text of :func:`nested` (``json.dumps`` recurses once per level)."""
    return '{"a": ' * levels + leaf + "}" * levels


def deep_meta_scene_text(levels: int, leaf: str = "1") -> str:
    """The text of a valid scene but for its ``meta``, ``levels`` objects deep."""
    return json.dumps(make_scene()).replace("{", '{"meta": ' + nested_text(levels, leaf) + ", ", 1)
