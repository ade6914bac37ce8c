"""Validation of scene documents: JSON Schema errors and the checks the schema cannot express.

Everything here yields ``(path parts, message)`` pairs; :func:`first_problem` turns the
first one in document order into a :class:`SceneError`.  The order of the stages and
what "first" means are described in :mod:`jetsolve.scene.document`.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path

from jsonschema import Draft202012Validator
from jsonschema.exceptions import ValidationError

from jetsolve.errors import SceneError, json_pointer
from jetsolve.scene.timeline import timeline_errors

__all__ = ["SCHEMA_PATH", "ELEMENT_TYPES", "TEMPLATE_NAMES", "load_schema", "show", "first_problem"]

SCHEMA_PATH = Path(__file__).resolve().parents[3] / "shared/schema/scene.schema.json"
ELEMENT_TYPES = ("curve", "circle", "helix", "grid", "poisson")
# Gradient-template names allowed in each dimension (matrices: see the schema).
TEMPLATE_NAMES = {
    2: ("spin", "stretch", "shear"),
    3: ("Sxy", "Sxz", "Syz", "Rx", "Ry", "Rz", "Sh1", "Sh2", "Sh3"),
}

_PARTICLE_KEYS = frozenset(
    {
        "position",
        "sigma",
        "order",
        "momentum",
        "mu",
        "targetVelocity",
        "targetGradient",
        "id",
        "element",
        "name",
    }
)
_SHOW_LIMIT = 60
#: Deepest nesting of a document (itself level 1): copies and the walks below recurse once
#: per level, and ``json`` reads a thousand levels, so a deeper one is refused first.
MAX_DEPTH = 64
# Numbers a scene may hold: |x| <= MAX_MAGNITUDE everywhere but ``meta`` (and a poisson
# ``seed``, a label), sigma >= MIN_LENGTH, and boxes at least MIN_LENGTH and MIN_RELATIVE_EXTENT
# of their largest coordinate wide. Every length then lies in [1e-12, 2e12], so squares, cubes
# and sixth powers of lengths and of their ratios (at most ~1e24) stay inside float64
# (1e-308 to 1e308; the sums first break near lengths of 1e-160 and 1e150), and a box holds
# ~4e6 distinct float64 values per axis (a grid of 1024 samples never collapses).
MAX_MAGNITUDE = 1e12
MIN_LENGTH = 1e-12
MIN_RELATIVE_EXTENT = 1e-9
#: Most turns of a helix: its frames are sampled 128 times a turn before the particle count is
#: known (1e5 turns took 4 GB), and past 1000 turns no scene has a particle per turn.
MAX_TURNS = 1000
#: Stands in for a clean particle (``_particle_clean``) in the non-finite and schema stages.
_CLEAN_STAND_IN = {"position": [0, 0], "sigma": 1, "order": 0, "momentum": [0, 0]}
_JSON_TYPES = {
    "number": "a number",
    "integer": "an integer",
    "string": "a string",
    "object": "an object",
    "array": "an array",
    "boolean": "a boolean",
    "null": "null",
}


# --------------------------------------------------------------------------- schema


@functools.cache
def _schema() -> dict:
    with SCHEMA_PATH.open(encoding="utf-8") as fh:
        return json.load(fh)


@functools.cache
def _validator() -> Draft202012Validator:
    return Draft202012Validator(_schema())


@functools.cache
def _particle_validator() -> Draft202012Validator:
    root = _schema()
    return Draft202012Validator(
        {"$schema": root["$schema"], "$defs": root["$defs"], "$ref": "#/$defs/particle"}
    )


def load_schema() -> dict:
    """The scene JSON Schema, read once from :data:`SCHEMA_PATH`.

    Returns
    -------
    dict
        A copy of the schema (mutating it does not affect validation).
    """
    return copy.deepcopy(_schema())


# --------------------------------------------------------------------------- messages


def show(value) -> str:
    """Compact JSON text of a value for messages, cut to about 60 characters."""
    try:
        text = json.dumps(value, allow_nan=True, separators=(", ", ": "))
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= _SHOW_LIMIT else text[: _SHOW_LIMIT - 3] + "..."


def _count(n: int, noun: str, plural: str | None = None) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {plural or noun + 's'}"


def _schema_message(err: ValidationError) -> tuple[str | None, str]:
    """(extra path key or None, message) for one jsonschema error."""
    kind, limit, value = err.validator, err.validator_value, err.instance
    if kind == "required":
        missing = next(k for k in limit if k not in value)
        return missing, f'missing required property "{missing}"'
    if kind == "additionalProperties":
        allowed = list(err.schema.get("properties", {}))
        extra = next(k for k in value if k not in allowed)
        return extra, f'unknown property "{extra}" (allowed: {", ".join(allowed)})'
    if kind == "not":
        return None, (err.schema.get("description") or f"{show(value)} is not allowed here").rstrip(
            "."
        )
    if kind == "type":
        names = [limit] if isinstance(limit, str) else list(limit)
        return None, f"{show(value)} is not " + " or ".join(_JSON_TYPES.get(t, t) for t in names)
    if kind == "enum":
        return None, f"{show(value)} is not one of " + ", ".join(show(v) for v in limit)
    if kind == "const":
        return None, f"{show(value)} is not {show(limit)}"
    if kind == "minimum":
        return None, f"{show(value)} is less than the minimum {show(limit)}"
    if kind == "maximum":
        return None, f"{show(value)} is greater than the maximum {show(limit)}"
    if kind == "exclusiveMinimum":
        return None, f"{show(value)} is not greater than {show(limit)}"
    if kind == "exclusiveMaximum":
        return None, f"{show(value)} is not less than {show(limit)}"
    if kind in ("minItems", "maxItems", "minProperties", "maxProperties"):
        nouns = ("item", "items") if kind.endswith("Items") else ("property", "properties")
        bound = "fewer than the minimum" if kind.startswith("min") else "more than the maximum"
        return None, f"{show(value)} has {_count(len(value), *nouns)}, {bound} {limit}"
    if kind == "minLength":
        return None, f"{show(value)} is shorter than {_count(limit, 'character')}"
    return None, err.message


def _doc_order(doc, parts) -> tuple[int, ...]:
    """Sort key placing a path in document order (missing keys after existing ones)."""
    key = []
    node = doc
    for part in parts:
        if isinstance(node, dict):
            keys = list(node)
            key.append(keys.index(part) if part in node else len(keys))
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            key.append(part)
            node = node[part]
        else:
            key.append(0)
            node = None
    return tuple(key)


def _first(doc, errors: Iterator[tuple[tuple, str]]) -> SceneError | None:
    """First (parts, message) pair in document order (stable), as a SceneError."""
    best = None
    best_key = None
    for parts, message in errors:
        key = _doc_order(doc, parts)
        if best is None or key < best_key:
            best, best_key = (parts, message), key
    return None if best is None else SceneError(json_pointer(best[0]), best[1])


def _validation_errors(validator, instance, prefix: tuple) -> Iterator[tuple[tuple, str]]:
    for err in validator.iter_errors(instance):
        while err.context:  # anyOf/oneOf: descend to the first nested error
            err = min(err.context, key=lambda e: _doc_order(instance, e.absolute_path))
        extra, message = _schema_message(err)
        parts = prefix + tuple(err.absolute_path) + ((extra,) if extra is not None else ())
        yield parts, message


def _is_number(x) -> bool:
    return type(x) is int or type(x) is float


def _is_vector(v) -> bool:
    return (
        type(v) is list and 2 <= len(v) <= 3 and all(type(x) is int or type(x) is float for x in v)
    )


def _is_matrix(m) -> bool:
    return type(m) is list and 2 <= len(m) <= 3 and all(_is_vector(row) for row in m)


def _is_id(x) -> bool:
    return type(x) is str and len(x) >= 1


def _particle_fast_ok(p) -> bool:
    """Conservative quick test: True only for particles the schema accepts.

    jsonschema costs ~0.4 ms per particle, too slow for 10^4-particle scenes and
    live edits, so particles passing this test skip it.  False means "not sure":
    the particle then goes through the schema, which reports the actual error.
    """
    if type(p) is not dict or not _PARTICLE_KEYS.issuperset(p):
        return False
    sigma, order = p.get("sigma"), p.get("order")
    if not (
        _is_vector(p.get("position"))
        and _is_number(sigma)
        and sigma > 0
        and type(order) is int
        and order in (0, 1)
    ):
        return False
    if "targetVelocity" in p:
        vector, matrix, forbidden = "targetVelocity", "targetGradient", ("momentum", "mu")
    else:
        vector, matrix, forbidden = "momentum", "mu", ("targetGradient",)
    if not _is_vector(p.get(vector)) or any(k in p for k in forbidden):
        return False
    if (order == 1) != (matrix in p) or (order == 1 and not _is_matrix(p[matrix])):
        return False
    return all(_is_id(p[k]) for k in ("id", "element") if k in p) and (
        "name" not in p or type(p["name"]) is str
    )


def _particle_clean(p, d: int) -> bool:
    """Conservative quick test: True only for a particle with no problem at all in a ``d``-D scene.

    It passes the schema (as :func:`_particle_fast_ok`), holds only finite numbers and
    has the lengths ``d`` needs, so none of the non-finite, schema or semantic stages
    finds anything in it except what involves other parts of the document (an unknown
    element), which :func:`_semantic_errors` still checks.  A live edit's particles all
    pass, so its validation skips the generic walks (a 200-particle 3D edit: 6.6 ms
    down to ~2 ms; one function, as a call costs as much as a check here).
    """
    if type(p) is not dict or not _PARTICLE_KEYS.issuperset(p):
        return False
    sigma, order = p.get("sigma"), p.get("order")
    if not (
        (type(sigma) is float or type(sigma) is int)
        and sigma > 0
        and type(order) is int
        and (order == 0 or order == 1)
    ):
        return False
    if "targetVelocity" in p:
        if "momentum" in p or "mu" in p:
            return False
        rows = [p.get("position"), p["targetVelocity"]]
        matrix = p.get("targetGradient")
    else:
        if "targetGradient" in p:
            return False
        rows = [p.get("position"), p.get("momentum")]
        matrix = p.get("mu")
    if order == 1:
        if type(matrix) is not list or len(matrix) != d:
            return False
        rows += matrix
    elif matrix is not None or "mu" in p or "targetGradient" in p:
        return False
    for row in rows:
        if type(row) is not list or len(row) != d:
            return False
        for x in row:
            if type(x) is not float and type(x) is not int:
                return False
    try:  # a NaN or an infinity makes the sum non-finite; a huge integer overflows
        if not math.isfinite(sum(map(sum, rows)) + sigma):
            return False
    except OverflowError:
        return False
    in_range = max(map(max, rows)) <= MAX_MAGNITUDE and min(map(min, rows)) >= -MAX_MAGNITUDE
    if not (in_range and MIN_LENGTH <= sigma <= MAX_MAGNITUDE):
        return False
    return all(_is_id(p[k]) for k in ("id", "element") if k in p) and (
        "name" not in p or type(p["name"]) is str
    )


def _schema_errors(doc) -> Iterator[tuple[tuple, str]]:
    """All JSON Schema errors of doc as (path parts, message) pairs."""
    particles = doc.get("particles") if isinstance(doc, dict) else None
    if not isinstance(particles, list):
        yield from _validation_errors(_validator(), doc, ())
        return
    # Same errors as validating doc whole: the particles are validated one by one
    # (the fast ones skipped) and the rest of the document with no particles.
    yield from _validation_errors(_validator(), {**doc, "particles": []}, ())
    for i, p in enumerate(particles):
        if p is not _CLEAN_STAND_IN and not _particle_fast_ok(p):
            yield from _validation_errors(_particle_validator(), p, ("particles", i))


def _nonfinite_errors(value, parts=()) -> Iterator[tuple[tuple, str]]:
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _nonfinite_errors(v, parts + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _nonfinite_errors(v, parts + (i,))
    elif isinstance(value, float) and not math.isfinite(value):
        yield parts, f"{show(value)} is not a finite number"
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > sys.float_info.max:
        yield parts, f"{show(value)} is too large for a floating-point number"


# --------------------------------------------------------------------------- semantic checks


def _vector_errors(value, parts, d) -> Iterator[tuple[tuple, str]]:
    if len(value) != d:
        yield parts, f"{show(value)} has {_count(len(value), 'number')}; a {d}D scene needs {d}"


def _matrix_errors(value, parts, d) -> Iterator[tuple[tuple, str]]:
    if len(value) != d:
        widths = {len(row) for row in value}
        shape = f"{len(value)}x{widths.pop()}" if len(widths) == 1 else f"{len(value)}-row"
        yield parts, f"{shape} matrix {show(value)} in a {d}D scene; expected {d}x{d}"
        return
    for r, row in enumerate(value):
        if len(row) != d:
            yield (
                parts + (r,),
                f"row {show(row)} has {_count(len(row), 'number')}; a {d}D scene needs {d}",
            )


def _nonzero_errors(value, parts) -> Iterator[tuple[tuple, str]]:
    if not any(v != 0 for v in value):
        yield parts, f"{show(value)} has zero length; a direction is needed"


def _box_errors(obj, parts, d) -> Iterator[tuple[tuple, str]]:
    """Lengths of obj["min"], obj["max"] and min < max per axis."""
    lo, hi = obj["min"], obj["max"]
    yield from _vector_errors(lo, parts + ("min",), d)
    yield from _vector_errors(hi, parts + ("max",), d)
    if len(lo) == d and len(hi) == d:
        for axis in range(d):
            least = max(MIN_LENGTH, MIN_RELATIVE_EXTENT * max(abs(lo[axis]), abs(hi[axis])))
            if not lo[axis] < hi[axis]:
                yield (
                    parts + ("max", axis),
                    f"max {show(hi[axis])} is not greater than min {show(lo[axis])} on axis {axis}",
                )
            elif not hi[axis] - lo[axis] >= least:
                yield (
                    parts + ("max", axis),
                    f"max {show(hi[axis])} is not at least {least:.3g} above min "
                    f"{show(lo[axis])} on axis {axis} (a box spans at least {MIN_LENGTH:g} and "
                    f"{MIN_RELATIVE_EXTENT:g} of its largest coordinate)",
                )


def _particle_errors(p, parts, d, element_ids) -> Iterator[tuple[tuple, str]]:
    for key in ("position", "momentum", "targetVelocity"):
        if key in p:
            yield from _vector_errors(p[key], parts + (key,), d)
    for key in ("mu", "targetGradient"):
        if key in p:
            yield from _matrix_errors(p[key], parts + (key,), d)
    yield from _small_length_errors(p["sigma"], parts + ("sigma",), "sigma")
    yield from _element_reference_errors(p, parts, element_ids)


def _element_reference_errors(p, parts, element_ids) -> Iterator[tuple[tuple, str]]:
    if "element" in p and p["element"] not in element_ids:
        yield parts + ("element",), f"unknown element {show(p['element'])} (no element has this id)"


def _gradient_errors(g, parts, d) -> Iterator[tuple[tuple, str]]:
    if "matrix" in g:
        yield from _matrix_errors(g["matrix"], parts + ("matrix",), d)
    for t, term in enumerate(g.get("terms", ())):
        if term["name"] not in TEMPLATE_NAMES[d]:
            yield (
                parts + ("terms", t, "name"),
                f"{show(term['name'])} is not a {d}D template (use {', '.join(TEMPLATE_NAMES[d])})",
            )


def _range_errors(value, parts) -> Iterator[tuple[tuple, str]]:
    """Numbers of ``value`` past MAX_MAGNITUDE (a poisson ``seed`` is a label, not a quantity)."""
    if isinstance(value, dict):
        for k, v in value.items():
            if k != "seed":
                yield from _range_errors(v, parts + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _range_errors(v, parts + (i,))
    elif _is_number(value) and abs(value) > MAX_MAGNITUDE:
        yield parts, f"{show(value)} is out of range (at most {MAX_MAGNITUDE:g} in magnitude)"


def _small_length_errors(length, parts, name: str) -> Iterator[tuple[tuple, str]]:
    """Values of a length (a number or a profile's numbers) below MIN_LENGTH."""
    if isinstance(length, dict):
        for k, v in length.items():
            yield from _small_length_errors(v, parts + (k,), name)
    elif isinstance(length, list):
        for i, v in enumerate(length):
            yield from _small_length_errors(v, parts + (i,), name)
    elif _is_number(length) and length < MIN_LENGTH:
        yield parts, f"{name} {show(length)} is less than the smallest length {MIN_LENGTH:g}"


def _element_size_errors(e, parts) -> Iterator[tuple[tuple, str]]:
    """Sizes, radii and spacings below MIN_LENGTH; helix turns past MAX_TURNS."""
    yield from _small_length_errors(e["sigma"], parts + ("sigma",), "sigma")
    if "radius" in e:
        yield from _small_length_errors(e["radius"], parts + ("radius",), "radius")
    spacing = e.get("sampling", {}).get("spacing")
    if spacing is not None:
        yield from _small_length_errors(spacing, parts + ("sampling", "spacing"), "spacing")
    if e.get("turns", 0) > MAX_TURNS:
        yield parts + ("turns",), f"{show(e['turns'])} turns is more than the most, {MAX_TURNS}"


def _element_errors(e, parts, d) -> Iterator[tuple[tuple, str]]:
    kind = e["type"]
    yield from _element_size_errors(e, parts)
    if kind == "helix" and d != 3:
        yield parts + ("type",), f'"helix" needs a 3D scene; this scene has dim {d}'
        return
    if kind == "curve":
        points = e["controlPoints"]
        for i, point in enumerate(points):
            yield from _vector_errors(point, parts + ("controlPoints", i), d)
        if e.get("closed", False) and len(points) < 3:
            yield (
                parts + ("controlPoints",),
                f"a closed curve needs at least 3 control points, got {len(points)}",
            )
        elif all(point == points[0] for point in points):
            yield (
                parts + ("controlPoints",),
                f"control points {show(points)} are all equal; the curve has no length",
            )
    if kind in ("circle", "helix"):
        yield from _vector_errors(e["center"], parts + ("center",), d)
    if "normal" in e:
        if d != 3:
            yield (
                parts + ("normal",),
                f"normal {show(e['normal'])} is only allowed in a 3D scene (dim is {d})",
            )
        else:
            yield from _vector_errors(e["normal"], parts + ("normal",), d)
            yield from _nonzero_errors(e["normal"], parts + ("normal",))
    if "axis" in e:
        yield from _vector_errors(e["axis"], parts + ("axis",), d)
        yield from _nonzero_errors(e["axis"], parts + ("axis",))
    if kind in ("grid", "poisson"):
        yield from _box_errors(e, parts, d)
    if "counts" in e:
        yield from _vector_errors(e["counts"], parts + ("counts",), d)
    if "velocity" in e:
        yield from _vector_errors(e["velocity"], parts + ("velocity",), d)
    if "gradient" in e:
        yield from _gradient_errors(e["gradient"], parts + ("gradient",), d)


def _semantic_errors(doc, clean=None) -> Iterator[tuple[tuple, str]]:
    """Checks beyond the schema; assumes the document passed the schema.

    ``clean`` (optional) is the particle list of :func:`_clean_particles_stood_in`: a
    stood-in particle's lengths are known to be right, only its ids are checked.
    """
    d = doc["dim"]
    for key, value in doc.items():
        if key == "particles":  # a stand-in's particle was found in range
            for i, p in enumerate(value):
                if clean is None or clean[i] is not _CLEAN_STAND_IN:
                    yield from _range_errors(p, (key, i))
        elif key != "meta":
            yield from _range_errors(value, (key,))
    yield from _box_errors(doc["bounds"], ("bounds",), d)
    first_element: dict[str, int] = {}
    for k, e in enumerate(doc["elements"]):
        if e["id"] in first_element:
            yield (
                ("elements", k, "id"),
                f"duplicate element id {show(e['id'])} (also at "
                f"/elements/{first_element[e['id']]}/id)",
            )
        else:
            first_element[e["id"]] = k
        yield from _element_errors(e, ("elements", k), d)
    first_particle: dict[str, int] = {}
    for i, p in enumerate(doc["particles"]):
        if "id" in p:
            if p["id"] in first_particle:
                yield (
                    ("particles", i, "id"),
                    f"duplicate particle id {show(p['id'])} (also at "
                    f"/particles/{first_particle[p['id']]}/id)",
                )
            else:
                first_particle[p["id"]] = i
        if clean is not None and clean[i] is _CLEAN_STAND_IN:
            yield from _element_reference_errors(p, ("particles", i), first_element)
            continue
        yield from _particle_errors(p, ("particles", i), d, first_element)
    if "timeline" in doc:
        yield from timeline_errors(doc["timeline"], lambda s, at: _particle_errors(s, at, d, {}))


def _all_finite(value) -> bool:
    """True when no number in value is NaN, infinite or beyond float range.

    The same test as ``_nonfinite_errors`` without its generators (a fifth of a live
    edit's parse time): that one runs only to locate a problem this finds.
    """
    stack = [value]
    while stack:
        item = stack.pop()
        kind = type(item)
        if kind is list:
            stack.extend(item)
        elif item is _CLEAN_STAND_IN:  # stands in for a particle already found finite
            continue
        elif kind is dict:
            stack.extend(item.values())
        elif kind is float:
            if not math.isfinite(item):
                return False
        elif kind is int:
            if abs(item) > sys.float_info.max:
                return False
        elif (
            isinstance(item, (dict, list, float, int))
            and not isinstance(item, bool)
            and any(True for _ in _nonfinite_errors(item))  # subclasses: the exact walk
        ):
            return False
    return True


def _clean_particles_stood_in(doc):
    """``doc`` with every clean particle (:func:`_particle_clean`) replaced by a trivial valid one.

    Indices are kept, so the errors of the other particles keep their paths.
    """
    if type(doc) is not dict:
        return doc
    d, particles = doc.get("dim"), doc.get("particles")
    if type(d) is not int or d not in (2, 3) or type(particles) is not list:
        return doc
    stood_in = [_CLEAN_STAND_IN if _particle_clean(p, d) else p for p in particles]
    return {**doc, "particles": stood_in}


def depth_error(doc) -> SceneError | None:
    """The first container (in document order) nested deeper than MAX_DEPTH, as a SceneError."""
    if not isinstance(doc, (dict, list)):
        return None
    path: list = []
    stack = [iter(doc.items() if isinstance(doc, dict) else enumerate(doc))]
    while stack:
        for key, child in stack[-1]:
            if isinstance(child, (dict, list)):
                path.append(key)
                if len(stack) == MAX_DEPTH:
                    return SceneError(json_pointer(path), f"nested deeper than {MAX_DEPTH} levels")
                stack.append(iter(child.items() if isinstance(child, dict) else enumerate(child)))
                break
        else:
            stack.pop()
            if path:
                path.pop()
    return None


def first_problem(doc) -> SceneError | None:
    """The first problem of a current-version document: depth, non-finite, schema, semantics."""
    too_deep = depth_error(doc)
    if too_deep is not None:
        return too_deep
    # Clean particles hold no non-finite number and no schema error: those two stages
    # check stand-ins for them (errors are still ordered by ``doc``).
    rest = _clean_particles_stood_in(doc)
    stages = (
        (_schema_errors(rest),)
        if _all_finite(rest)
        else (_nonfinite_errors(rest), _schema_errors(rest))
    )
    for errors in stages:
        error = _first(doc, errors)
        if error is not None:
            return error
    clean = rest.get("particles") if rest is not doc else None
    return _first(doc, _semantic_errors(doc, clean))
