"""A scene's optional ``timeline``: its semantic checks and the :class:`Timeline` it gives.

The schema (``$defs/timeline``) fixes the shape; the checks here are the ones it cannot express,
each located at its field: a keyed particle's lengths and sigma (through the particle checks of
``checks``), ids unique within a key, the same ids in every key, no two keys at one time.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator

from jetsolve.timeline.keyframes import Keyframe, Timeline

__all__ = ["parse_timeline", "timeline_errors", "timeline_of"]

Errors = Iterator[tuple[tuple, str]]


def _show(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def timeline_errors(timeline: dict, particle_errors: Callable[[dict, tuple], Errors]) -> Errors:
    """Problems of a schema-valid ``timeline`` as (path parts, message) pairs, in document order.

    ``particle_errors(state, parts)`` checks one keyed state's lengths (d numbers, d x d) and
    sigma, as for a scene's particles.
    """
    root = ("timeline", "keys")
    keys = timeline["keys"]
    first_time: dict[float, int] = {}
    first_ids: list[str] | None = None
    for k, key in enumerate(keys):
        at = root + (k,)
        if key["time"] in first_time:
            yield (
                at + ("time",),
                f"two keys at time {_show(key['time'])} (also /timeline/keys/"
                f"{first_time[key['time']]}/time)",
            )
        else:
            first_time[key["time"]] = k
        seen: dict[str, int] = {}
        duplicated = False
        for i, state in enumerate(key["particles"]):
            yield from particle_errors(state, at + ("particles", i))
            if state["id"] in seen:
                yield (
                    at + ("particles", i, "id"),
                    f"duplicate particle id {_show(state['id'])} in this key (also at "
                    f"/timeline/keys/{k}/particles/{seen[state['id']]}/id)",
                )
                duplicated = True
            else:
                seen[state["id"]] = i
        if duplicated:  # that error says it; the id sets are compared once ids are unique
            continue
        if first_ids is None:
            first_ids = list(seen)
            continue
        missing = [i for i in first_ids if i not in seen]
        if missing:
            yield (
                at + ("particles",),
                f"the key has no state for particle {_show(missing[0])}, which "
                "/timeline/keys/0 has: every key holds the same particle ids",
            )
        extra = [i for i in seen if i not in first_ids]
        if extra:
            yield (
                at + ("particles", seen[extra[0]], "id"),
                f"particle {_show(extra[0])} is not in /timeline/keys/0: every key holds the "
                "same particle ids",
            )


def parse_timeline(doc: dict) -> Timeline | None:
    """The :class:`Timeline` of a validated scene document, or None when it has none."""
    timeline = doc.get("timeline")
    if timeline is None:
        return None
    keys = [
        Keyframe.from_particles(
            key["time"],
            {
                state["id"]: {
                    "position": state["position"],
                    "momentum": state["momentum"],
                    "mu": state.get("mu"),
                    "sigma": state["sigma"],
                }
                for state in key["particles"]
            },
        )
        for key in timeline["keys"]
    ]
    return Timeline(
        keys, timeline.get("interpolation", "bezier"), loop=bool(timeline.get("loop", False))
    )


def timeline_of(scene) -> Timeline | None:
    """The :class:`Timeline` of a parsed :class:`~jetsolve.scene.document.Scene`, or None."""
    return None if scene.timeline is None else parse_timeline({"timeline": scene.timeline})
