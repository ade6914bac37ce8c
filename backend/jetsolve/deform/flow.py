"""The flow map of a velocity field and its Jacobian, integrated together by RK4.

A point x moves by x' = u(x, t); its Jacobian Q = dx(t)/dx(0) by Q' = grad u(x, t) Q (the thesis's
eq. 3.13). A divergence-free u keeps det Q = 1, which the deform report checks. Fields are
anything with ``velocity_and_gradient(points, t)``: :class:`SteadyField` adapts a still field
(a :class:`~jetsolve.field.jet_field.JetField`), and a keyframed u(x, t) plugs in unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple, Protocol

import numpy as np

from jetsolve.errors import Cancelled

__all__ = ["GRID_SAMPLING_TOL", "FlowMap", "SteadyField", "TimeField", "flow_map"]

#: Points integrated together: bounds the (m, d, d) temporaries of the four RK4 stages.
POINTS_PER_CHUNK = 1 << 15


class TimeField(Protocol):
    """A velocity field that may change with time."""

    @property
    def dim(self) -> int: ...

    def velocity_and_gradient(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """u (m, d) and grad u (m, d, d) with ``grad[:, i, l] = du_i/dx_l`` at time t."""
        ...


#: Truncation of the field when it is sampled on a grid for the fast map (:mod:`.grid_flow`):
#: its error is far below the cubic interpolation's.
GRID_SAMPLING_TOL = 1e-6


class SteadyField:
    """A field that does not change with time (a designed scene's :class:`JetField`).

    Besides the protocol it gives what the fast map (:mod:`.grid_flow`) uses: ``steady``,
    ``length_scale`` (the smallest sigma) and ``velocity_grid`` (the compiled tensor-grid sums).
    """

    steady = True

    def __init__(self, field):
        self._field = field
        self._sampling = None

    @property
    def dim(self) -> int:
        return self._field.dim

    @property
    def length_scale(self) -> float | None:
        sigma = getattr(self._field, "sigma", None)
        return float(np.min(sigma)) if sigma is not None and np.size(sigma) else None

    def velocity_grid(self, axes, t: float) -> np.ndarray:
        """u at the nodes of ``np.meshgrid(*axes, indexing="ij")``, shape (*nodes, d)."""
        del t  # steady
        f = self._field
        if self._sampling is None:
            self._sampling = type(f)(
                f.positions,
                f.momenta,
                f.mu,
                f.sigma,
                a=f.a,
                tol=max(f.tol, GRID_SAMPLING_TOL) if f.tol > 0 else 0.0,
                backend="numba",
            )
        return self._sampling.velocity_on_grid(axes)

    def velocity_and_gradient(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        del t  # steady
        u, grad = self._field.velocity_and_gradient(points)
        return u, grad


class FlowMap(NamedTuple):
    """Where each point ends and the Jacobian of the map there."""

    points: np.ndarray  # (m, d)
    jacobian: np.ndarray  # (m, d, d): d end / d start


def _rk4_chunk(field: TimeField, x: np.ndarray, t0: float, dt: float, steps: int, stop=None):
    d = x.shape[1]
    q = np.broadcast_to(np.eye(d), (x.shape[0], d, d)).copy()

    def rate(xs, qs, t):
        u, g = field.velocity_and_gradient(xs, t)
        return u, g @ qs

    t = t0
    for _ in range(steps):
        if stop is not None and stop():
            raise Cancelled("the deformation was cancelled")
        k1x, k1q = rate(x, q, t)
        k2x, k2q = rate(x + 0.5 * dt * k1x, q + 0.5 * dt * k1q, t + 0.5 * dt)
        k3x, k3q = rate(x + 0.5 * dt * k2x, q + 0.5 * dt * k2q, t + 0.5 * dt)
        k4x, k4q = rate(x + dt * k3x, q + dt * k3q, t + dt)
        x = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
        q = q + dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
        t += dt
    return x, q


def flow_map(
    field: TimeField,
    points,
    duration: float,
    steps: int,
    *,
    start: float = 0.0,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> FlowMap:
    """Move ``points`` from time ``start`` to ``start + duration`` (negative: backward).

    Parameters
    ----------
    field : TimeField
    points : array_like, shape (m, d)
    duration : float
        Edit time T; a negative T runs the flow backward (the preimages of the points).
    steps : int
        RK4 steps over the whole duration (the error of each point falls as steps^-4).
    should_stop, progress : callables, optional
        ``should_stop`` is checked at every step, and returning True raises
        :class:`~jetsolve.errors.Cancelled`; ``progress`` is told the fraction done after each
        chunk of points.
    """
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != field.dim:
        raise ValueError(f"points must have shape (m, {field.dim}), got {x.shape}")
    if not np.isfinite(duration):
        raise ValueError(f"the edit time must be finite, got {duration}")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    steps = int(steps)
    dt = float(duration) / steps
    ends = np.empty_like(x)
    jac = np.empty((x.shape[0], x.shape[1], x.shape[1]))
    for lo in range(0, x.shape[0], POINTS_PER_CHUNK):
        if should_stop is not None and should_stop():
            raise Cancelled("the deformation was cancelled")
        hi = min(lo + POINTS_PER_CHUNK, x.shape[0])
        ends[lo:hi], jac[lo:hi] = _rk4_chunk(field, x[lo:hi], float(start), dt, steps, should_stop)
        if progress is not None:
            progress(hi / x.shape[0])
    return FlowMap(ends, jac)
