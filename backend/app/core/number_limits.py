"""The range of the numbers the server takes outside scene documents (those jetsolve checks).

Integers go to SQLite and numpy as 64-bit values: a parameter past ``2**63 - 1`` is refused
by its model (422 naming it) instead of overflowing there (a 500). Coordinates follow the
scene checks of jetsolve: at most ``1e12`` in magnitude, and a box at least ``1e-9`` of its
largest coordinate wide (and ``1e-12`` at the least) on every axis, so that no sum over a
box or its grid overflows or loses every digit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated

from pydantic import Field

__all__ = [
    "INT64_MAX",
    "MAX_COORDINATE",
    "MIN_EXTENT",
    "MIN_RELATIVE_EXTENT",
    "Coordinate",
    "box_problem",
]

INT64_MAX = 2**63 - 1
#: Largest magnitude of a coordinate (jetsolve's scene checks use the same).
MAX_COORDINATE = 1e12
#: Narrowest box, relative to its largest coordinate and absolute (same as jetsolve's).
MIN_RELATIVE_EXTENT = 1e-9
MIN_EXTENT = 1e-12

Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE, allow_inf_nan=False)]


def box_problem(lo: Sequence[float], hi: Sequence[float]) -> tuple[int, str] | None:
    """``(axis, why)`` for the first axis on which the box ``[lo, hi]`` is too narrow, or None."""
    for axis, (a, b) in enumerate(zip(lo, hi)):
        least = max(MIN_EXTENT, MIN_RELATIVE_EXTENT * max(abs(a), abs(b)))
        if not b - a >= least:
            return axis, (
                f"max {b} is not at least {least:.3g} above min {a} on axis {axis} "
                f"(a box spans at least {MIN_EXTENT:g} and {MIN_RELATIVE_EXTENT:g} of its "
                "largest coordinate)"
            )
    return None
