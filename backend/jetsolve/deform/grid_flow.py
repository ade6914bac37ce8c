"""The backward map of a regular grid of samples, fast: paths through a sampled field, on a
coarse lattice, interpolated to every sample and checked against exact paths.

:func:`backward_map` gives what :func:`~jetsolve.deform.flow.flow_map` gives for the points of
a tensor grid run backward over T (their preimages y and the Jacobian B = dy/dx), in three
approximations, each cubic and each controlled by one cell size h (default the field's smallest
sigma / ``CELLS_PER_SIGMA``):

1. the velocity is sampled on a node grid of spacing h over the region the paths can reach
   (once for a steady field, at every RK4 stage time otherwise) and read, with its gradient,
   from its cubic B-spline (:mod:`._cubic`);
2. the paths and their Jacobians are integrated (RK4, compiled) from the nodes of a lattice of
   spacing h over the samples' box, not from every sample: the map of a smooth flow is smooth
   on the scale of sigma;
3. the lattice's displacement y - x and B are read at every sample from their cubic B-spline.
   When the lattice would not be much coarser than the samples, every sample runs its own path.

Then the check: ``CHECK_SAMPLES`` samples (the grid's corners among them) also run the exact
path (:func:`~jetsolve.deform.flow.flow_map` through the field itself). When the largest
distance between the two preimages is above the tolerance (default ``TOLERANCE_CELLS`` of the
samples' smallest spacing), or B's error above ``JACOBIAN_TOLERANCE``, h is halved, at most
``MAX_REFINEMENTS`` times. The check's figures go in the result (:class:`MapCheck`). A path
that leaves the sampled region runs exact.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from jetsolve.deform import _cubic
from jetsolve.deform.flow import TimeField, flow_map
from jetsolve.errors import Cancelled

__all__ = [
    "CELLS_PER_SIGMA",
    "CHECK_SAMPLES",
    "JACOBIAN_TOLERANCE",
    "MAX_REFINEMENTS",
    "TOLERANCE_CELLS",
    "MapCheck",
    "backward_map",
]

#: Cells of the sampled velocity and of the map lattice per smallest sigma of the field.
CELLS_PER_SIGMA = 4.0
#: Samples whose path is also integrated exactly, to measure the map's error.
CHECK_SAMPLES = 64
#: Default tolerance of the map at the check samples, in the samples' smallest spacing.
TOLERANCE_CELLS = 0.05
#: Tolerance of B at the check samples (max norm), relative to max(1, max |B_exact|).
JACOBIAN_TOLERANCE = 1e-2
#: Halvings of h when the check is above the tolerance.
MAX_REFINEMENTS = 2
#: Sampled nodes beyond the region on every side (a boundary's error decays by 0.27 a node).
MARGIN_NODES = 4
#: Nodes of the map lattice beyond the samples on every side (each is a path to integrate;
#: with the cubic padding two keep the edge samples as accurate as the inside, one does not).
LATTICE_MARGIN_NODES = 2
#: Fewest cells of the map lattice per axis (a cubic needs a few to follow a curved map).
LATTICE_FEWEST_CELLS = 4
#: Nodes added by odd reflection beyond those before the B-spline prefilter.
PAD_NODES = 8
#: Most nodes of a sampled velocity grid; past it the region is cut (paths leaving it run exact).
MAX_GRID_NODES = {2: 1 << 22, 3: 1 << 22}
#: The lattice runs only when it has at most this fraction of the samples' count.
LATTICE_FRACTION = 0.25


@dataclass(frozen=True)
class MapCheck:
    """How the map was made and how far it is from the exact paths at the check samples."""

    cell: float  # h, world units
    lattice: tuple | None  # nodes per axis of the map lattice; None: every sample's own path
    velocity_grid: tuple  # nodes per axis of the sampled velocity
    check_samples: int
    max_error: float | None  # largest |y - y_exact| at the check samples; None: not checked
    max_jacobian_error: float | None  # largest |B - B_exact| (max norm), None without B
    tolerance: float
    refinements: int
    exact_paths: int  # paths that left the sampled velocity and ran exact

    def to_dict(self) -> dict:
        out = asdict(self)
        names = {
            "velocity_grid": "velocityGrid",
            "check_samples": "checkSamples",
            "max_error": "maxError",
            "max_jacobian_error": "maxJacobianError",
            "exact_paths": "exactPaths",
        }
        out = {names.get(k, k): v for k, v in out.items()}
        for key in ("lattice", "velocityGrid"):
            out[key] = None if out[key] is None else [int(n) for n in out[key]]
        return out


def _mesh(axes) -> np.ndarray:
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _node_axes(
    lo, hi, h: float, margin: float, extra: int = MARGIN_NODES, fewest: int = 1
) -> list[np.ndarray]:
    """Node coordinates covering [lo - margin, hi + margin] per axis, spacing <= h and at
    least ``fewest`` cells, plus ``extra`` nodes each side."""
    axes = []
    for a, b in zip(np.asarray(lo) - margin, np.asarray(hi) + margin):
        cells = max(fewest, math.ceil((b - a) / h - 1e-9))
        step = (b - a) / cells if b > a else h
        axes.append(a + step * np.arange(-extra, cells + extra + 1))
    return axes


def _geo(axes, pad: int = 0) -> np.ndarray:
    """Origin and 1 / h of the grid of ``axes`` grown by ``pad`` nodes each side, and the index
    range of ``axes``' own nodes in it (where paths may go)."""
    h = [ax[1] - ax[0] for ax in axes]
    origin = [ax[0] - pad * hk for ax, hk in zip(axes, h)]
    first = [float(pad)] * len(axes)
    last = [float(pad + ax.size - 1) for ax in axes]
    return np.array(origin + [1.0 / hk for hk in h] + first + last)


def _velocity_on(field: TimeField, axes, t: float) -> np.ndarray:
    """The field's velocity at the nodes of ``axes`` at time t, shape (*nodes, d)."""
    on_grid = getattr(field, "velocity_grid", None)
    if on_grid is not None:
        return np.asarray(on_grid(axes, t), dtype=float)
    u, _ = field.velocity_and_gradient(_mesh(axes), t)
    return np.asarray(u, dtype=float).reshape(*(ax.size for ax in axes), len(axes))


class _SampledVelocity:
    """The velocity's B-spline coefficients on one node grid, by time (steady: one array)."""

    def __init__(self, field: TimeField, lo, hi, h: float, time: float):
        d = field.dim
        steady = bool(getattr(field, "steady", False))
        margin = MARGIN_NODES * h
        axes = _node_axes(lo, hi, h, margin)
        first = _velocity_on(field, axes, time)
        # how far a path can go over |T|, from the fastest sampled velocity, with room to spare
        reach = 1.25 * abs(time) * float(np.sqrt((first**2).sum(-1)).max(initial=0.0))
        cap = MAX_GRID_NODES[d]
        extent = np.asarray(hi) - np.asarray(lo)
        most = max(0.0, ((cap ** (1 / d)) - 2 * MARGIN_NODES - 1) * h - float(extent.max())) / 2
        reach = min(reach, most)
        if reach > margin:
            axes = _node_axes(lo, hi, h, reach)
            first = _velocity_on(field, axes, time)
        self.axes, self.geo, self.field, self.steady = axes, _geo(axes, PAD_NODES), field, steady
        self._cache = {float(time): _cubic.bspline_coefficients(first, PAD_NODES)}

    @property
    def shape(self) -> tuple:
        return tuple(ax.size for ax in self.axes)

    def at(self, t: float) -> np.ndarray:
        if self.steady:
            return next(iter(self._cache.values()))
        key = float(t)
        if key not in self._cache:
            if len(self._cache) > 3:  # the previous step's times are not needed again
                self._cache.pop(next(iter(self._cache)))
            values = _velocity_on(self.field, self.axes, t)
            self._cache[key] = _cubic.bspline_coefficients(values, PAD_NODES)
        return self._cache[key]


def _paths(velocity: _SampledVelocity, starts, time, steps, with_jacobian, stop, progress):
    """Backward RK4 paths of ``starts`` through the sampled velocity (from T to 0)."""
    m, d = starts.shape
    x = np.array(starts, dtype=float)
    q = np.broadcast_to(np.eye(d), (m, d, d)).copy() if with_jacobian else None
    escaped = np.zeros(m, dtype=bool)
    dt = -float(time) / steps
    t = float(time)
    for k in range(steps):
        if stop is not None and stop():
            raise Cancelled("the deformation was cancelled")
        v0, vm, v1 = velocity.at(t), velocity.at(t + 0.5 * dt), velocity.at(t + dt)
        _cubic.rk4_step(v0, vm, v1, velocity.geo, x, q, dt, escaped)
        t += dt
        if progress is not None:
            progress((k + 1) / steps)
    return x, q, escaped


def _check_indices(shape: tuple, count: int) -> np.ndarray:
    """Flat indices of the grid's corners and of ``count`` samples spread at random (seeded)."""
    total = math.prod(shape)
    corners = [
        np.ravel_multi_index(tuple((n - 1) * ((c >> k) & 1) for k, n in enumerate(shape)), shape)
        for c in range(1 << len(shape))
    ]
    rng = np.random.default_rng(0)
    spread = rng.choice(total, size=min(count, total), replace=False)
    return np.unique(np.concatenate([corners, spread]))


def _one_attempt(field, axes, time, steps, h, with_jacobian, stop, progress):
    targets_shape = tuple(ax.size for ax in axes)
    lo = np.array([ax[0] for ax in axes])
    hi = np.array([ax[-1] for ax in axes])
    lattice_axes = _node_axes(lo, hi, h, 0.0, LATTICE_MARGIN_NODES, LATTICE_FEWEST_CELLS)
    lattice_shape = tuple(ax.size for ax in lattice_axes)
    direct = (
        min(targets_shape) < 8
        or math.prod(lattice_shape) > LATTICE_FRACTION * math.prod(targets_shape)
        or any(ax[1] - ax[0] <= (b[1] - b[0]) for ax, b in zip(lattice_axes, axes))
    )
    starts = _mesh(axes) if direct else _mesh(lattice_axes)
    velocity = _SampledVelocity(field, starts.min(0), starts.max(0), h, time)
    x, q, escaped = _paths(velocity, starts, time, steps, with_jacobian, stop, progress)
    if np.any(escaped):
        exact = flow_map(field, starts[escaped], -float(time), steps, start=float(time))
        x[escaped] = exact.points
        if q is not None:
            q[escaped] = exact.jacobian
    d = len(axes)
    if direct:
        return x, q, None, velocity.shape, int(escaped.sum())
    channels = [(x - starts).reshape(*lattice_shape, d)]
    if q is not None:
        channels.append(q.reshape(*lattice_shape, d * d))
    coefficients = _cubic.bspline_coefficients(np.concatenate(channels, axis=-1), PAD_NODES)
    targets = _mesh(axes)
    values = _cubic.sample(coefficients, _geo(lattice_axes, PAD_NODES), targets)
    y = targets + values[:, :d]
    b = values[:, d:].reshape(-1, d, d) if q is not None else None
    return y, b, lattice_shape, velocity.shape, int(escaped.sum())


def backward_map(
    field: TimeField,
    axes,
    time: float,
    steps: int,
    *,
    with_jacobian: bool = True,
    length_scale: float | None = None,
    tolerance: float | None = None,
    check_samples: int = CHECK_SAMPLES,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, np.ndarray | None, MapCheck]:
    """Preimages over T (and B = dy/dx) of the points of ``np.meshgrid(*axes, indexing="ij")``.

    Parameters
    ----------
    field : TimeField
        With ``length_scale`` (its smallest sigma) unless given here; ``velocity_grid(axes, t)``
        and ``steady`` are used when it has them.
    axes : sequence of d 1-D arrays
        Evenly spaced sample coordinates per axis (at least 2 each).
    time : float
        Edit time T: the paths run from time T back to 0.
    steps : int
        RK4 steps along each path.
    tolerance : float, optional
        Largest preimage error accepted at the check samples (world units); default
        ``TOLERANCE_CELLS`` of the samples' smallest spacing.
    check_samples : int
        Samples spread at random whose exact paths check the map (the corners besides); 0: no
        check and no refinement (``max_error`` None), for previews.

    Returns
    -------
    y : (M, d), B : (M, d, d) or None, check : MapCheck
    """
    axes = [np.asarray(ax, dtype=float) for ax in axes]
    if len(axes) != field.dim or any(ax.ndim != 1 or ax.size < 1 for ax in axes):
        raise ValueError(f"axes must be {field.dim} 1-D arrays of sample coordinates")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    if not math.isfinite(time):
        raise ValueError(f"the edit time must be finite, got {time}")
    sigma = length_scale if length_scale is not None else getattr(field, "length_scale", None)
    if sigma is None or not sigma > 0 or not math.isfinite(sigma):
        raise ValueError("the field gives no length scale (smallest sigma) for the map's lattice")
    spacings = [ax[1] - ax[0] for ax in axes if ax.size > 1]
    spacing = float(min(spacings)) if spacings else float(sigma)
    tol = float(tolerance) if tolerance is not None else TOLERANCE_CELLS * spacing
    shape = tuple(ax.size for ax in axes)
    checked = check_samples > 0
    check = _check_indices(shape, int(check_samples)) if checked else np.zeros(0, dtype=int)
    if checked:
        exact = flow_map(field, _mesh(axes)[check], -float(time), int(steps), start=float(time))
    h = float(sigma) / CELLS_PER_SIGMA
    for refinement in range(MAX_REFINEMENTS + 1):
        y, b, lattice, grid_shape, escaped = _one_attempt(
            field, axes, float(time), int(steps), h, with_jacobian, should_stop, progress
        )
        if not checked:
            error = b_error = None
            break
        error = float(np.linalg.norm(y[check] - exact.points, axis=1).max())
        b_error = None if b is None else float(np.abs(b[check] - exact.jacobian).max())
        b_tol = JACOBIAN_TOLERANCE * max(1.0, float(np.abs(exact.jacobian).max()))
        good = error <= tol and (b_error is None or b_error <= b_tol)
        last = refinement == MAX_REFINEMENTS or (lattice is None and h <= spacing / 4)
        if good or last:
            break
        h /= 2
    report = MapCheck(
        cell=h,
        lattice=lattice,
        velocity_grid=grid_shape,
        check_samples=int(check.size),
        max_error=error,
        max_jacobian_error=b_error,
        tolerance=tol,
        refinements=refinement,
        exact_paths=escaped,
    )
    return y, b, report
