"""Expansion of scene "elements" (generators) into constrained particles.

An element is a dict of the scene format (already validated against the JSON Schema);
:func:`expand_element` turns it into the particles it stands for, each with a target
velocity and, for 1-jets with a gradient template, a target velocity gradient.

Element keys
------------
Common: ``id`` (str), ``type`` ("curve" | "circle" | "helix" | "grid" | "poisson"),
``order`` (0 | 1, default 0), ``sampling`` ({"count": n} or {"spacing": h}; default
spacing = the mean sigma), ``sigma`` (a profile, ``profiles.py``; required).

Curve-like types (curve, circle, helix): particles evenly spaced in arc length
(``Curve.sample``); sigma and ``speed`` (profile, default 1.0) are evaluated at each
particle's arc-length fraction; target velocity = speed * T; ``frame`` ("frenet" |
"bishop", default "frenet"; 3D only, 2D always uses (T, N)); ``gradient``:
{"mode": "relative" | "absolute" (default "relative"), "terms": [{"name", "weight"}],
"matrix": d x d} in the local frame, placed as R G R^T.

- ``curve``: ``controlPoints`` (>= 2 points of length dim), ``spline`` ("polyline" |
  "catmull-rom" | "bspline", default "catmull-rom"; Catmull-Rom is centripetal),
  ``closed`` (default false).
- ``circle``: ``center``, ``radius``, ``normal`` (3D only, default [0, 0, 1]),
  counter-clockwise about the normal, starting at center + radius * e1 (``curves.py``).
- ``helix`` (3D only): ``center`` (base centre), ``axis`` (default [0, 1, 0]), ``radius``,
  ``pitch`` (rise per turn), ``turns``.

Box types (grid, poisson): ``min``, ``max``; ``sigma`` must be a number (there is no
arc length to vary along); ``velocity`` (constant target, default zeros);
``gradient``: {"mode", "matrix", "terms"} in the world frame (R = I).

- ``grid``: cell-centred (``layouts.grid_points``), ``counts`` per axis or
  ``sampling.spacing`` (default spacing sigma); ``sampling.count`` is not accepted.
- ``poisson``: ``radius`` (minimum distance; default ``sampling.spacing``, else sigma),
  ``seed`` (default 0).

The target gradient's trace is removed (a divergence-free field cannot have one) and the
amount reported in ``GeneratedParticles.removed_trace``.  It is None for 0-jets (a
template on a 0-jet element is ignored) and for 1-jets without a template.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from jetsolve.geometry.curves import Circle, Curve, Helix
from jetsolve.geometry.frames import FRAME_MODES
from jetsolve.geometry.layouts import MAX_POINTS, grid_points, poisson_disk
from jetsolve.geometry.profiles import Profile, parse_profile
from jetsolve.geometry.splines import SPLINE_KINDS, SplineCurve
from jetsolve.geometry.templates import combine_templates, place_in_frames
from jetsolve.kernel.basis import remove_trace

__all__ = [
    "ELEMENT_TYPES",
    "CURVE_TYPES",
    "GRADIENT_MODES",
    "COINCIDENT_TOL",
    "GeneratedParticles",
    "expand_element",
]

ELEMENT_TYPES = ("curve", "circle", "helix", "grid", "poisson")
CURVE_TYPES = ("curve", "circle", "helix")
GRADIENT_MODES = ("relative", "absolute")
# Particles closer than this times the smallest sigma count as coincident.
COINCIDENT_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class GeneratedParticles:
    """Constrained particles made by one element.

    Attributes
    ----------
    element_id : str
    positions : ndarray, shape (n, d)
    sigma : ndarray, shape (n,)
    order : int
        0 or 1.
    target_velocity : ndarray, shape (n, d)
    target_gradient : ndarray, shape (n, d, d) or None
        Trace-free world-frame targets, ``[:, i, l] = du_i/dx_l``; None for 0-jets or
        without a gradient template.
    gradient_mode : str
        "relative" (added to the gradient of the velocity-only solution) or "absolute".
    frames : ndarray, shape (n, d, d) or None
        Local frames (columns T, N(, B)) of curve-like elements; None for grid/poisson.
    removed_trace : float
        Trace removed from the template G (trace(R G R^T) = trace(G)); 0 without one.
    """

    element_id: str
    positions: np.ndarray
    sigma: np.ndarray
    order: int
    target_velocity: np.ndarray
    target_gradient: np.ndarray | None
    gradient_mode: str
    frames: np.ndarray | None
    removed_trace: float = 0.0

    def __post_init__(self):
        for name in ("positions", "sigma", "target_velocity", "target_gradient", "frames"):
            value = getattr(self, name)
            if value is not None:
                value.setflags(write=False)

    def __len__(self) -> int:
        return int(self.positions.shape[0])


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _number(element: Mapping, key: str, default=None, positive: bool = False) -> float:
    value = element.get(key, default)
    if value is None:
        raise ValueError(f"missing required key {key!r}")
    if not _is_number(value) or not np.isfinite(value) or (positive and value <= 0):
        want = "a number > 0" if positive else "a finite number"
        raise ValueError(f"{key} must be {want}, got {value!r}")
    return float(value)


def _float_array(value) -> np.ndarray | None:
    """``value`` as a finite float array, or None if it is not one (strings, ragged lists...)."""
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr if np.all(np.isfinite(arr)) else None


def _vector(element: Mapping, key: str, dim: int, default=None) -> np.ndarray:
    value = element.get(key, default)
    if value is None:
        raise ValueError(f"missing required key {key!r}")
    arr = _float_array(value)
    if arr is None or arr.shape != (dim,):
        raise ValueError(f"{key} must be a list of {dim} finite numbers, got {value!r}")
    return arr


def _choice(element: Mapping, key: str, choices: Sequence[str], default: str) -> str:
    value = element.get(key, default)
    if value not in choices:
        raise ValueError(f"{key} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def _sampling(element: Mapping, default_spacing: float) -> tuple[int | None, float | None]:
    """(count, spacing) with exactly one set."""
    spec = element.get("sampling")
    if spec is None:
        return None, default_spacing
    if not isinstance(spec, Mapping) or len(spec) != 1 or not ({"count", "spacing"} & set(spec)):
        raise ValueError(f"sampling must be {{'count': n}} or {{'spacing': h}}, got {spec!r}")
    if "count" in spec:
        count = spec["count"]
        if not isinstance(count, numbers.Integral) or isinstance(count, bool) or count < 1:
            raise ValueError(f"sampling.count must be an integer >= 1, got {count!r}")
        return int(count), None
    spacing = spec["spacing"]
    if not _is_number(spacing) or not np.isfinite(spacing) or spacing <= 0:
        raise ValueError(f"sampling.spacing must be a number > 0, got {spacing!r}")
    return None, float(spacing)


def _gradient_spec(element: Mapping, dim: int) -> tuple[np.ndarray | None, str]:
    """(G or None, mode) from the optional ``gradient`` key."""
    spec = element.get("gradient")
    if spec is None:
        return None, "relative"
    if not isinstance(spec, Mapping):
        raise ValueError(f"gradient must be an object, got {spec!r}")
    mode = spec.get("mode", "relative")
    if mode not in GRADIENT_MODES:
        raise ValueError(f"gradient.mode must be 'relative' or 'absolute', got {mode!r}")
    terms = spec.get("terms", [])
    if not isinstance(terms, Sequence) or isinstance(terms, str):
        raise ValueError(f"gradient.terms must be a list, got {terms!r}")
    pairs = []
    for k, term in enumerate(terms):
        if not isinstance(term, Mapping) or "name" not in term:
            raise ValueError(
                f"gradient.terms[{k}] must be {{'name': ..., 'weight': ...}}, got {term!r}"
            )
        pairs.append((term["name"], term.get("weight", 1.0)))
    matrix = spec.get("matrix")
    if matrix is not None:
        arr = _float_array(matrix)
        if arr is None or arr.shape != (dim, dim):
            raise ValueError(
                f"gradient.matrix must be a {dim} x {dim} matrix of finite numbers, got {matrix!r}"
            )
    try:
        local = combine_templates(pairs, dim, matrix)
    except ValueError as exc:
        raise ValueError(f"gradient.{exc}") from None
    return local, mode


def _build_curve(element: Mapping, kind: str, dim: int) -> Curve:
    if kind == "curve":
        points = element.get("controlPoints")
        arr = _float_array(points)
        if arr is None or arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] != dim:
            raise ValueError(
                f"controlPoints must be a list of >= 2 points of {dim} finite numbers, got "
                f"{points!r}"
            )
        spline = _choice(element, "spline", SPLINE_KINDS, "catmull-rom")
        closed = element.get("closed", False)
        if not isinstance(closed, bool):
            raise ValueError(f"closed must be true or false, got {closed!r}")
        if closed and arr.shape[0] < 3:
            raise ValueError(
                f"controlPoints needs >= 3 points for a closed curve, got {arr.shape[0]}"
            )
        try:
            return SplineCurve(arr, kind=spline, closed=closed)
        except ValueError as exc:
            raise ValueError(str(exc).replace("control_points", "controlPoints")) from None
    if kind == "circle":
        center = _vector(element, "center", dim)
        radius = _number(element, "radius", positive=True)
        if dim == 2:
            if "normal" in element:
                raise ValueError(f"normal is 3D only, got {element['normal']!r} with dim 2")
            return Circle(center, radius)
        normal = _vector(element, "normal", 3, [0.0, 0.0, 1.0])
        if not np.any(normal):
            raise ValueError(f"normal must be non-zero, got {element['normal']!r}")
        return Circle(center, radius, normal)
    if dim != 3:
        raise ValueError(f"helix needs dim 3, got {dim}")
    axis = _vector(element, "axis", 3, [0.0, 1.0, 0.0])
    if not np.any(axis):
        raise ValueError(f"axis must be non-zero, got {element['axis']!r}")
    return Helix(
        _vector(element, "center", 3),
        _number(element, "radius", positive=True),
        _number(element, "pitch"),
        _number(element, "turns", positive=True),
        axis,
    )


def _positive_sigma(profile: Profile) -> None:
    if profile.minimum <= 0:
        raise ValueError(f"sigma must be > 0 everywhere, got minimum {profile.minimum!r}")


def _expand_curve(
    element: Mapping, kind: str, dim: int, order: int, eid: str, limit: int
) -> GeneratedParticles:
    curve = _build_curve(element, kind, dim)
    if "sigma" not in element:
        raise ValueError("missing required key 'sigma'")
    sigma_profile = parse_profile(element["sigma"], "sigma")
    _positive_sigma(sigma_profile)
    speed_profile = parse_profile(element.get("speed", 1.0), "speed")
    frame = _choice(element, "frame", FRAME_MODES, "frenet")
    count, spacing = _sampling(element, sigma_profile.mean)
    samples = curve.sample(count=count, spacing=spacing, frame=frame, limit=limit)
    local, mode = _gradient_spec(element, dim)
    gradient, removed = None, 0.0
    if order == 1 and local is not None:
        trace_free, trace = remove_trace(local)
        gradient, removed = place_in_frames(trace_free, samples.frames), float(trace)
    return GeneratedParticles(
        element_id=eid,
        positions=samples.positions,
        sigma=sigma_profile(samples.fraction),
        order=order,
        target_velocity=speed_profile(samples.fraction)[:, None] * samples.tangents,
        target_gradient=gradient,
        gradient_mode=mode,
        frames=samples.frames,
        removed_trace=removed,
    )


def _expand_box(
    element: Mapping, kind: str, dim: int, order: int, eid: str, limit: int
) -> GeneratedParticles:
    lo, hi = _vector(element, "min", dim), _vector(element, "max", dim)
    if np.any(hi <= lo):
        raise ValueError(
            f"max must exceed min on every axis, got min {lo.tolist()}, max {hi.tolist()}"
        )
    sigma_spec = element.get("sigma")
    if isinstance(sigma_spec, Mapping):
        raise ValueError(
            f"sigma must be a number for a {kind} element (a profile needs a curve), got "
            f"{sigma_spec!r}"
        )
    sigma = _number(element, "sigma", positive=True)
    if kind == "grid":
        counts = element.get("counts")
        if counts is not None:
            if "sampling" in element:
                raise ValueError("give either counts or sampling for a grid, not both")
            if (
                not isinstance(counts, Sequence)
                or len(counts) != dim
                or not all(
                    isinstance(c, numbers.Integral) and not isinstance(c, bool) and c >= 1
                    for c in counts
                )
            ):
                raise ValueError(f"counts must be a list of {dim} integers >= 1, got {counts!r}")
            positions = grid_points(lo, hi, counts=[int(c) for c in counts], limit=limit)
        else:
            count, spacing = _sampling(element, sigma)
            if count is not None:
                raise ValueError(
                    "a grid takes counts per axis or sampling.spacing, not sampling.count"
                )
            positions = grid_points(lo, hi, spacing=spacing, limit=limit)
    else:
        _, default_radius = _sampling(element, sigma)
        if default_radius is None:
            raise ValueError(
                "a poisson element takes radius (or sampling.spacing), not sampling.count"
            )
        radius = _number(element, "radius", default_radius, positive=True)
        seed = element.get("seed", 0)
        if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        positions = poisson_disk(lo, hi, radius, seed=int(seed), limit=limit)
    n = positions.shape[0]
    velocity = _vector(element, "velocity", dim, [0.0] * dim)
    local, mode = _gradient_spec(element, dim)
    gradient, removed = None, 0.0
    if order == 1 and local is not None:
        trace_free, trace = remove_trace(local)
        gradient, removed = np.repeat(trace_free[None], n, axis=0), float(trace)
    return GeneratedParticles(
        element_id=eid,
        positions=positions,
        sigma=np.full(n, sigma),
        order=order,
        target_velocity=np.repeat(velocity[None], n, axis=0),
        target_gradient=gradient,
        gradient_mode=mode,
        frames=None,
        removed_trace=removed,
    )


def _check_distinct(positions: np.ndarray, sigma: np.ndarray) -> None:
    if positions.shape[0] == 0:
        raise ValueError("generates no particles")
    pairs = cKDTree(positions).query_pairs(
        COINCIDENT_TOL * float(sigma.min()), output_type="ndarray"
    )
    if len(pairs):
        i, j = sorted(pairs[0].tolist())
        raise ValueError(
            f"generates two particles at the same position {positions[i].tolist()} (particles {i} "
            f"and {j})"
        )


def expand_element(
    element: Mapping, dim: int, max_particles: int = MAX_POINTS
) -> GeneratedParticles:
    """Particles generated by one scene element (module docstring for the keys).

    Parameters
    ----------
    element : dict
        The element as in the scene document.
    dim : {2, 3}
        The scene's dimension.
    max_particles : int
        Refuse an element that would generate more, before generating them (a count of 1e8
        must not take the time and memory of 1e8 particles to be refused).

    Returns
    -------
    GeneratedParticles

    Raises
    ------
    ValueError
        Naming the element id and the offending key and value, e.g.
        ``element 'helix1': helix needs dim 3, got 2``; also when the element generates no
        particles or two at the same position.
    """
    if dim not in (2, 3) or isinstance(dim, bool):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not isinstance(element, Mapping):
        raise ValueError(f"element must be an object, got {element!r}")
    eid = element.get("id")
    if not isinstance(eid, str):
        raise ValueError(f"element id must be a string, got {eid!r}")
    try:
        kind = _choice(element, "type", ELEMENT_TYPES, None)
        order = element.get("order", 0)
        if order not in (0, 1) or isinstance(order, bool):
            raise ValueError(f"order must be 0 or 1, got {order!r}")
        expand = _expand_curve if kind in CURVE_TYPES else _expand_box
        particles = expand(element, kind, dim, int(order), eid, max_particles)
        _check_distinct(particles.positions, particles.sigma)
    except ValueError as exc:
        raise ValueError(f"element {eid!r}: {exc}") from None
    return particles
