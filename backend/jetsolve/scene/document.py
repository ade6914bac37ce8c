"""The scene format: read, migrate, validate and convert Jetfield scene documents.

A scene document is JSON following ``shared/schema/scene.schema.json`` (JSON Schema
2020-12).  Validation runs in a fixed order and raises a :class:`SceneError` for the
first problem found, located by a JSON pointer:

1. ``schemaVersion`` (missing, not an integer, newer than supported, not migrated), then
   nesting deeper than ``MAX_DEPTH`` (64) levels;
2. non-finite numbers (Python's ``json`` accepts ``NaN`` and ``Infinity``);
3. the JSON Schema;
4. semantic checks the schema cannot express: lengths equal to ``dim``, ``dim x dim``
   matrices, numbers within ``MAX_MAGNITUDE`` (1e12; ``meta`` is free), sigma at least
   ``MIN_LENGTH``, bounds ``min < max`` per axis and wide enough, unique element and particle ids,
   particles referring to existing elements, helix only in 3D, circle normals only in
   3D, non-zero normals and axes, template names of the scene's dimension, closed
   curves with at least 3 control points.

Within steps 2-4 "first" means first in document order (keys in the order they
appear, array items by index; a problem with an object itself comes before problems
inside it).  A missing or unexpected property is reported at the property's own path
(parent path + ``/name``).

Notes
-----
Steps 2-4 live in :mod:`jetsolve.scene.checks`.  Migrations live in :data:`MIGRATIONS`:
``MIGRATIONS[v]`` turns a version-``v`` document into a version ``v + 1`` one.  Version 1 is
the first, so it is empty.
"""

from __future__ import annotations

import copy
import functools
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from jetsolve.errors import SceneError
from jetsolve.scene.checks import (
    ELEMENT_TYPES,
    MAX_DEPTH,
    SCHEMA_PATH,
    TEMPLATE_NAMES,
    depth_error,
    first_problem,
    load_schema,
    show,
)

__all__ = [
    "ELEMENT_TYPES",
    "MIGRATIONS",
    "SCHEMA_PATH",
    "SCHEMA_VERSION",
    "TEMPLATE_NAMES",
    "ParticleSpec",
    "Scene",
    "load_scene",
    "load_schema",
    "migrate",
    "parse_scene",
    "read_scene_file",
    "scene_to_dict",
    "validate_scene",
]

SCHEMA_VERSION = 1
# MIGRATIONS[v](doc) -> doc of version v + 1 (schemaVersion is then set by migrate).
MIGRATIONS: dict[int, Callable[[dict], dict]] = {}


# --------------------------------------------------------------------------- data


def _frozen(value, name: str, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be an array of numbers with shape {shape}, got {value!r}"
        ) from exc
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    arr.flags.writeable = False
    return arr


def _as_float(value) -> float:
    """float(value), or NaN when it is not a number (the caller's check then fails)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _optional_str(value, name: str) -> None:
    if value is not None and not isinstance(value, str):
        raise ValueError(f"{name} must be a string or None, got {value!r}")


@dataclass(frozen=True, eq=False)
class ParticleSpec:
    """One particle of a scene, as stored in the document.

    A particle is free (``momentum`` given, plus ``mu`` for order 1) or constrained
    (``target_velocity`` given, plus ``target_gradient`` for order 1).  Arrays are
    float64 and read-only.

    Attributes
    ----------
    position : ndarray, shape (d,)
    sigma : float
        Kernel size, > 0.
    order : int
        0 (0-jet) or 1 (1-jet).
    momentum : ndarray, shape (d,), or None
    mu : ndarray, shape (d, d), or None
        ``mu[j][k]``, see the conventions page.  Only for free 1-jets.
    target_velocity : ndarray, shape (d,), or None
    target_gradient : ndarray, shape (d, d), or None
        ``target_gradient[i][l] = du_i/dx_l``.  Only for constrained 1-jets.
    id, element, name : str or None
        Optional particle id, id of the generating element, label.
    """

    position: np.ndarray
    sigma: float
    order: int
    momentum: np.ndarray | None = None
    mu: np.ndarray | None = None
    target_velocity: np.ndarray | None = None
    target_gradient: np.ndarray | None = None
    id: str | None = None
    element: str | None = None
    name: str | None = None

    def __post_init__(self):
        try:
            position = np.array(self.position, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"position must be 2 or 3 numbers, got {self.position!r}") from exc
        if position.ndim != 1 or position.shape[0] not in (2, 3):
            raise ValueError(f"position must have shape (2,) or (3,), got shape {position.shape}")
        d = position.shape[0]
        set_ = functools.partial(object.__setattr__, self)
        set_("position", _frozen(position, "position", (d,)))
        sigma = _as_float(self.sigma)
        if not (math.isfinite(sigma) and sigma > 0):
            raise ValueError(f"sigma must be a finite number > 0, got {self.sigma!r}")
        set_("sigma", sigma)
        if isinstance(self.order, bool) or self.order not in (0, 1):
            raise ValueError(f"order must be 0 or 1, got {self.order!r}")
        set_("order", int(self.order))
        if (self.momentum is None) == (self.target_velocity is None):
            raise ValueError(
                "exactly one of momentum (free) and target_velocity (constrained) must be given"
            )
        free = self.momentum is not None
        # name, given, required for this particle
        matrices = (
            ("mu", self.mu, free and self.order == 1),
            ("target_gradient", self.target_gradient, not free and self.order == 1),
        )
        for name, value, wanted in matrices:
            if wanted and value is None:
                raise ValueError(
                    f"{name} is required for this particle (order {self.order}, "
                    f"{'free' if free else 'constrained'})"
                )
            if not wanted and value is not None:
                raise ValueError(
                    f"{name} is not allowed for this particle (order {self.order}, "
                    f"{'free' if free else 'constrained'})"
                )
            if value is not None:
                set_(name, _frozen(value, name, (d, d)))
        vector = "momentum" if free else "target_velocity"
        set_(vector, _frozen(getattr(self, vector), vector, (d,)))
        for name in ("id", "element", "name"):
            _optional_str(getattr(self, name), name)

    @classmethod
    def _all_from_valid(cls, docs: list) -> tuple[ParticleSpec, ...]:
        """From document particles that :func:`validate_scene` accepted, without its checks again.

        ``__post_init__`` runs numpy reductions per array, and even one ``np.array`` per array
        and particle adds up over a few hundred particles on every edit.  So each array field is
        converted once for all the particles that have it (validation proved equal lengths) and
        every particle gets a read-only row.
        """
        rows: dict[str, list] = {}
        for attr, key in _ARRAY_PARTICLE_FIELDS:
            have = [p.get(key) is not None for p in docs]
            if any(have):
                block = np.array([p[key] for p, h in zip(docs, have) if h], dtype=float)
                block.flags.writeable = False
                it = iter(block)
                rows[attr] = [next(it) if h else None for h in have]
            else:
                rows[attr] = [None] * len(docs)
        out = []
        new = object.__new__
        for i, p in enumerate(docs):
            self = new(cls)
            vars(self).update(
                position=rows["position"][i],
                sigma=float(p["sigma"]),
                order=p["order"],
                momentum=rows["momentum"][i],
                mu=rows["mu"][i],
                target_velocity=rows["target_velocity"][i],
                target_gradient=rows["target_gradient"][i],
                id=p.get("id"),
                element=p.get("element"),
                name=p.get("name"),
            )
            out.append(self)
        return tuple(out)

    @property
    def dim(self) -> int:
        """Dimension d of the particle's position."""
        return self.position.shape[0]

    @property
    def is_free(self) -> bool:
        """True for a free particle (momentum given), False for a constrained one."""
        return self.momentum is not None


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated scene.

    Attributes
    ----------
    dim : int
        2 or 3.
    kernel_a : float
        Kernel blend a in [0, 1] (1 = divergence-free).
    bounds_min, bounds_max : ndarray, shape (dim,)
        Box of interest, ``bounds_min < bounds_max`` on every axis.
    particles : tuple of ParticleSpec
    elements : tuple of dict
        Generator elements, kept as the validated JSON objects (expanded elsewhere).
    name, description : str or None
    meta : dict or None
        Free-form metadata, kept as is.
    timeline : dict or None
        The validated ``timeline`` object (keyframes), kept as is; see ``scene.timeline``.

    Notes
    -----
    Instances compare by identity; compare ``scene_to_dict`` outputs for equality.
    """

    dim: int
    kernel_a: float
    bounds_min: np.ndarray
    bounds_max: np.ndarray
    particles: tuple[ParticleSpec, ...] = ()
    elements: tuple[dict, ...] = ()
    name: str | None = None
    description: str | None = None
    meta: dict | None = None
    timeline: dict | None = None

    def __post_init__(self):
        if isinstance(self.dim, bool) or self.dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {self.dim!r}")
        d = int(self.dim)
        set_ = functools.partial(object.__setattr__, self)
        set_("dim", d)
        a = _as_float(self.kernel_a)
        if not 0.0 <= a <= 1.0:
            raise ValueError(f"kernel_a must be in [0, 1], got {self.kernel_a!r}")
        set_("kernel_a", a)
        lo = _frozen(self.bounds_min, "bounds_min", (d,))
        hi = _frozen(self.bounds_max, "bounds_max", (d,))
        if not np.all(lo < hi):
            raise ValueError(
                f"bounds_min must be < bounds_max on every axis, got {lo.tolist()} and "
                f"{hi.tolist()}"
            )
        set_("bounds_min", lo)
        set_("bounds_max", hi)
        particles = tuple(self.particles)
        for i, p in enumerate(particles):
            if not isinstance(p, ParticleSpec):
                raise ValueError(f"particles[{i}] must be a ParticleSpec, got {type(p).__name__}")
            if p.dim != d:
                raise ValueError(f"particles[{i}] has dimension {p.dim}, the scene has dim {d}")
        set_("particles", particles)
        elements = tuple(self.elements)
        for k, e in enumerate(elements):
            if not isinstance(e, Mapping):
                raise ValueError(f"elements[{k}] must be a dict, got {type(e).__name__}")
        set_("elements", elements)
        for name in ("name", "description"):
            _optional_str(getattr(self, name), name)
        if self.meta is not None and not isinstance(self.meta, Mapping):
            raise ValueError(f"meta must be a dict or None, got {type(self.meta).__name__}")

    @property
    def is_constrained(self) -> bool:
        """True when the scene needs a solve.

        That is when a particle is constrained (has a target velocity) or an element
        has not been expanded yet (no particle names it in ``element``).  A solved
        scene keeps its elements, but their particles are free.
        """
        if any(not p.is_free for p in self.particles):
            return True
        expanded = {p.element for p in self.particles}
        return any(e.get("id") not in expanded for e in self.elements)


# --------------------------------------------------------------------------- versions


def _version(doc: dict) -> int:
    """The document's schemaVersion as an int; SceneError if missing, invalid or too new."""
    if "schemaVersion" not in doc:
        raise SceneError("/schemaVersion", 'missing required property "schemaVersion"')
    v = doc["schemaVersion"]
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    if isinstance(v, bool) or not isinstance(v, int):
        raise SceneError("/schemaVersion", f"{show(v)} is not an integer schema version")
    if v > SCHEMA_VERSION:
        raise SceneError(
            "/schemaVersion",
            f"schemaVersion {v} is newer than this Jetfield supports ({SCHEMA_VERSION})",
        )
    if not all(u in MIGRATIONS for u in range(v, SCHEMA_VERSION)):
        raise SceneError(
            "/schemaVersion",
            f"schemaVersion {v} is not a known version (supported: {_known_versions()})",
        )
    return v


def _known_versions() -> str:
    known = {SCHEMA_VERSION} | {
        v for v in MIGRATIONS if all(u in MIGRATIONS for u in range(v, SCHEMA_VERSION))
    }
    return ", ".join(str(v) for v in sorted(known))


def migrate(doc: dict) -> dict:
    """Bring a scene document up to :data:`SCHEMA_VERSION`.

    Parameters
    ----------
    doc : dict
        A scene document of any supported version.  Not modified.

    Returns
    -------
    dict
        ``doc`` itself when it is already current, otherwise a migrated copy.

    Raises
    ------
    SceneError
        At ``/schemaVersion`` when it is missing, not an integer, newer than
        supported, or older with no chain of migrations up to the current version;
        at ``""`` when ``doc`` is not an object.
    """
    if not isinstance(doc, dict):
        raise SceneError("", f"a scene must be a JSON object, got {show(doc)}")
    v = _version(doc)
    if v == SCHEMA_VERSION:
        return doc
    too_deep = depth_error(doc)  # before the copy, which recurses once per level
    if too_deep is not None:
        raise too_deep
    out = copy.deepcopy(doc)
    while v < SCHEMA_VERSION:
        out = MIGRATIONS[v](out)
        v += 1
        out["schemaVersion"] = v
    return out


# --------------------------------------------------------------------------- public API


def validate_scene(doc: dict) -> None:
    """Validate a current-version scene document.

    Parameters
    ----------
    doc : dict
        Parsed JSON document.

    Raises
    ------
    SceneError
        For the first problem, in the order described in the module docstring,
        e.g. ``"/particles/3/sigma: -1 is not greater than 0"``.  An older (but
        migratable) document is refused too: call :func:`migrate` first.
    """
    if isinstance(doc, dict):
        v = _version(doc)
        if v < SCHEMA_VERSION:
            raise SceneError(
                "/schemaVersion",
                f"schemaVersion {v} is older than {SCHEMA_VERSION}; migrate the document first",
            )
    error = first_problem(doc)
    if error is not None:
        raise error


def read_scene_file(path: str | PathLike) -> dict:
    """Read a scene file as JSON (without validating it).

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    dict
        The parsed top-level object.

    Raises
    ------
    SceneError
        With path ``""`` and a message naming the file, when it cannot be read, is
        not UTF-8, is not JSON (with line and column), or is not a JSON object; at the
        path of the first container nested deeper than ``MAX_DEPTH`` levels.
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise SceneError("", f"cannot read scene file {file}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise SceneError(
            "", f"scene file {file} is not UTF-8 text (bad byte at offset {exc.start})"
        ) from exc
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError(
            "",
            f"scene file {file} is not valid JSON: {exc.msg} at line {exc.lineno}, column "
            f"{exc.colno}",
        ) from exc
    except RecursionError as exc:
        raise SceneError(
            "", f"scene file {file} is nested too deeply (at most {MAX_DEPTH} levels)"
        ) from exc
    if not isinstance(doc, dict):
        raise SceneError("", f"scene file {file} must hold a JSON object, got {show(doc)}")
    too_deep = depth_error(doc)
    if too_deep is not None:
        raise too_deep
    return doc


# (ParticleSpec attribute, document key)
_PARTICLE_FIELDS = (
    ("position", "position"),
    ("sigma", "sigma"),
    ("order", "order"),
    ("momentum", "momentum"),
    ("mu", "mu"),
    ("target_velocity", "targetVelocity"),
    ("target_gradient", "targetGradient"),
    ("id", "id"),
    ("element", "element"),
    ("name", "name"),
)
_ARRAY_FIELDS = frozenset({"position", "momentum", "mu", "target_velocity", "target_gradient"})
_ARRAY_PARTICLE_FIELDS = tuple(
    (attr, key) for attr, key in _PARTICLE_FIELDS if attr in _ARRAY_FIELDS
)


def parse_scene(doc: dict) -> Scene:
    """Migrate, validate and convert a scene document.

    Parameters
    ----------
    doc : dict
        Parsed JSON document of any supported version.  Not modified; the result
        shares no mutable state with it.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        See :func:`migrate` and :func:`validate_scene`.
    """
    doc = migrate(doc)
    validate_scene(doc)
    return Scene(
        dim=doc["dim"],
        kernel_a=doc["kernel"]["a"],
        bounds_min=doc["bounds"]["min"],
        bounds_max=doc["bounds"]["max"],
        particles=ParticleSpec._all_from_valid(doc["particles"]),
        elements=tuple(copy.deepcopy(e) for e in doc["elements"]),
        name=doc.get("name"),
        description=doc.get("description"),
        meta=copy.deepcopy(doc.get("meta")),
        timeline=copy.deepcopy(doc.get("timeline")),
    )


def load_scene(path: str | PathLike) -> Scene:
    """Read, migrate and validate a scene file: ``parse_scene(read_scene_file(path))``."""
    return parse_scene(read_scene_file(path))


def _particle_to_dict(p: ParticleSpec) -> dict:
    out = {"position": p.position.tolist(), "sigma": p.sigma, "order": p.order}
    if p.is_free:
        out["momentum"] = p.momentum.tolist()
        if p.mu is not None:
            out["mu"] = p.mu.tolist()
    else:
        out["targetVelocity"] = p.target_velocity.tolist()
        if p.target_gradient is not None:
            out["targetGradient"] = p.target_gradient.tolist()
    for key in ("id", "element", "name"):
        if getattr(p, key) is not None:
            out[key] = getattr(p, key)
    return out


def scene_to_dict(scene: Scene) -> dict:
    """JSON-ready scene document of the current version.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    dict
        Plain lists, floats, ints and strings; ``parse_scene`` of it gives back an
        equivalent scene.  Optional keys that are None are left out.
    """
    out = {"schemaVersion": SCHEMA_VERSION}
    for key in ("name", "description"):
        if getattr(scene, key) is not None:
            out[key] = getattr(scene, key)
    out.update(
        dim=scene.dim,
        kernel={"a": scene.kernel_a},
        bounds={"min": scene.bounds_min.tolist(), "max": scene.bounds_max.tolist()},
        particles=[_particle_to_dict(p) for p in scene.particles],
        elements=[copy.deepcopy(dict(e)) for e in scene.elements],
    )
    if scene.meta is not None:
        out["meta"] = copy.deepcopy(dict(scene.meta))
    if scene.timeline is not None:
        out["timeline"] = copy.deepcopy(dict(scene.timeline))
    return out
