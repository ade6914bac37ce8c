"""Vectorised streamline integration: many seeds, both directions, one field call per stage.

Notes
-----
Streamlines are integrated in arc length s, not time::

    dx/ds = sign * u(x) / |u(x)|

so a step h moves a head by (about) h world units whatever the local speed,
vertices are evenly spaced along the line (with ``max_turn``: at most ``step``
apart), and lengths and tolerances are in world units.  ``sign`` is +1 forward
and -1 backward.  The price is that the
direction field is singular at stagnation points: heads do not slow down
there, so :class:`~jetsolve.trace.termination.Stagnation` also stops a head whose
direction flips or that stalls within a step, and a DOPRI5 step collapsing
below ``1e-6 step`` ends the head as "stagnation" too.

Every head carries its own step size: fixed or turn-limited RK4, or adaptive
Dormand-Prince 5(4) (the step rules: ``steppers.py``).  After every accepted step the
termination events (``termination.py``) decide which heads stop and where.

This module is the reference implementation.  ``_compiled_kernels.py`` transcribes
the same loop and events into numba (per head, both heads of a seed in lock
step) and is used when the velocity is a ``_compiled_field.FastField``;
``tests/jetsolve/trace/test_compiled.py`` checks that both give the same lines.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from jetsolve.trace.steppers import dopri5_step, first_turn_steps, rk4_step, turn_limited_steps
from jetsolve.trace.termination import (
    REASON_CODE,
    REASONS,
    Bounds,
    Event,
    LoopClosure,
    MaxLength,
    MaxSteps,
    Stagnation,
    StepContext,
    row_sqnorm,
)

__all__ = [
    "CUT_EPS",
    "METHODS",
    "MIN_STEP_RATIO",
    "HeadTraces",
    "Streamline",
    "TraceCancelled",
    "TraceParams",
    "join_heads",
    "standard_events",
    "trace_heads",
]

Velocity = Callable[[np.ndarray], np.ndarray]

#: An adaptive step below MIN_STEP_RATIO * params.step means the direction field is singular
#: there (a stagnation point): the head stops with "stagnation".
MIN_STEP_RATIO = 1e-6
#: A stopping head's kept fraction at most this drops its step instead of cutting it.
CUT_EPS = 1e-12
#: Steps between two calls of should_stop.
CHECK_EVERY = 16
#: The integration methods of TraceParams.method.
METHODS = ("rk4", "dopri5")


class TraceCancelled(Exception):
    """Raised when ``should_stop()`` returned True during an integration."""


@dataclass(frozen=True)
class TraceParams:
    """Parameters of streamline integration (immutable).

    Parameters
    ----------
    method : {"rk4", "dopri5"}
        Classical Runge-Kutta (fixed steps, or turn-limited with
        ``max_turn``), or adaptive Dormand-Prince 5(4).
    step : float
        Step in arc length (world units): the fixed step of RK4 (its longest
        with ``max_turn``), the initial step of DOPRI5.
    rtol, atol : float
        DOPRI5 tolerances on the position (atol in world units).
    max_steps : int
        Accepted steps per direction (a line has at most ``2 max_steps + 1``
        vertices, one more when closed).
    max_length : float
        Arc length per direction (``inf``: unlimited).
    min_speed : float
        A vertex where ``|u| < min_speed`` ends the direction ("stagnation").
    loop_tolerance : float or None
        Distance under which the two heads of a line meet and close it;
        None means ``step``.  With ``max_turn``, the smaller of it and the
        step just taken.
    bounds_min, bounds_max : sequence of float or None
        Box the lines are clipped to; both None means unbounded.
    max_step : float or None
        Largest DOPRI5 step (keeps the polyline smooth); None means ``10 step``.
    max_turn : float or None
        RK4 only: the turn per step (radians, in (0, pi]) the step is
        shortened to where the line curls (module notes).  None: every step
        is ``step`` long.
    """

    method: str = "rk4"
    step: float = 0.01
    rtol: float = 1e-5
    atol: float = 1e-8
    max_steps: int = 2000
    max_length: float = math.inf
    min_speed: float = 1e-9
    loop_tolerance: float | None = None
    bounds_min: tuple[float, ...] | None = None
    bounds_max: tuple[float, ...] | None = None
    max_step: float | None = None
    max_turn: float | None = None

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        _check_positive("step", self.step)
        _check_positive("rtol", self.rtol)
        _check_positive("atol", self.atol)
        if (
            isinstance(self.max_steps, bool)
            or int(self.max_steps) != self.max_steps
            or self.max_steps < 1
        ):
            raise ValueError(f"max_steps must be an integer >= 1, got {self.max_steps!r}")
        object.__setattr__(self, "max_steps", int(self.max_steps))
        if not float(self.max_length) > 0:
            raise ValueError(f"max_length must be > 0, got {self.max_length!r}")
        if not (math.isfinite(self.min_speed) and self.min_speed >= 0):
            raise ValueError(f"min_speed must be >= 0 and finite, got {self.min_speed!r}")
        if self.loop_tolerance is not None:
            _check_positive("loop_tolerance", self.loop_tolerance)
        if self.max_step is not None:
            _check_positive("max_step", self.max_step)
        if self.max_turn is not None:
            if self.method != "rk4":
                raise ValueError(
                    f"max_turn applies to method 'rk4' only, got method {self.method!r}"
                )
            if isinstance(self.max_turn, bool) or not isinstance(
                self.max_turn, (int, float, np.floating)
            ):
                raise ValueError(
                    f"max_turn must be a number of radians in (0, pi], got {self.max_turn!r}"
                )
            if not 0 < float(self.max_turn) <= math.pi:
                raise ValueError(f"max_turn must be in (0, pi] radians, got {self.max_turn!r}")
            object.__setattr__(self, "max_turn", float(self.max_turn))
        if (self.bounds_min is None) != (self.bounds_max is None):
            raise ValueError("bounds_min and bounds_max must be given together")
        if self.bounds_min is not None:
            lo = np.asarray(self.bounds_min, dtype=float)
            hi = np.asarray(self.bounds_max, dtype=float)
            if lo.ndim != 1 or lo.shape != hi.shape or lo.shape[0] not in (2, 3):
                raise ValueError(
                    "bounds_min and bounds_max must both have length 2 or 3, "
                    f"got {lo.shape} and {hi.shape}"
                )
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
                raise ValueError(
                    f"bounds_min must be < bounds_max (finite), got {tuple(lo)} and {tuple(hi)}"
                )
            object.__setattr__(self, "bounds_min", tuple(float(v) for v in lo))
            object.__setattr__(self, "bounds_max", tuple(float(v) for v in hi))

    @property
    def resolved_loop_tolerance(self) -> float:
        return float(self.step if self.loop_tolerance is None else self.loop_tolerance)

    @property
    def resolved_max_step(self) -> float:
        return float(10.0 * self.step if self.max_step is None else self.max_step)

    @property
    def dim(self) -> int | None:
        return None if self.bounds_min is None else len(self.bounds_min)


def _check_positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True, eq=False)
class Streamline:
    """One streamline, both directions joined (immutable).

    Attributes
    ----------
    points : ndarray, shape (k, d)
        Vertices from the end of the backward part, through the seed, to the end
        of the forward part (the direction of the flow).  A closed line repeats
        its first vertex at the end.
    speeds : ndarray, shape (k,)
        ``|u|`` at each vertex.
    seed : ndarray, shape (d,)
    seed_index : int
        ``points[seed_index]`` is the seed.
    stop_forward, stop_backward : str
        Why each direction stopped, from :data:`jetsolve.trace.termination.REASONS`.
    closed : bool
        The two directions met ("loop").
    """

    points: np.ndarray
    speeds: np.ndarray
    seed: np.ndarray
    seed_index: int
    stop_forward: str
    stop_backward: str
    closed: bool

    @property
    def length(self) -> float:
        """Sum of the chord lengths."""
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())


def standard_events(params: TraceParams, n_heads: int) -> list[Event]:
    """The events every trace uses, in tie-breaking order.

    Parameters
    ----------
    params : TraceParams
    n_heads : int
        Number of heads (twice the number of seeds).

    Returns
    -------
    list of Event
        Bounds (when given), loop closure, max length (when finite),
        stagnation, max steps.
    """
    events: list[Event] = []
    if params.bounds_min is not None:
        events.append(Bounds(params.bounds_min, params.bounds_max))
    events.append(
        LoopClosure(
            params.resolved_loop_tolerance, n_heads, within_step=params.max_turn is not None
        )
    )
    if math.isfinite(params.max_length):
        events.append(MaxLength(params.max_length))
    events.append(Stagnation(params.min_speed))
    events.append(MaxSteps(params.max_steps))
    return events


class HeadTraces(NamedTuple):
    """Vertices of M heads, flat and grouped by head.

    Attributes
    ----------
    offsets : ndarray of int, shape (M + 1,)
        Vertices of head j are ``points[offsets[j]:offsets[j + 1]]``, the first
        being its start.
    points : ndarray, shape (N, d)
    speeds : ndarray, shape (N,)
    reasons : ndarray of int, shape (M,)
        Index into :data:`REASONS`.
    """

    offsets: np.ndarray
    points: np.ndarray
    speeds: np.ndarray
    reasons: np.ndarray


def _resolve(events: Sequence[Event], ctx: StepContext):
    """Winning (code, fraction, point, partner flag) per head of ctx; code -1: none."""
    n = ctx.heads.shape[0]
    code = np.full(n, -1)
    fraction = np.full(n, np.inf)
    points = None
    partner = np.zeros(n, dtype=bool)
    for ev in events:
        hit = ev(ctx)
        if hit is None:
            continue
        win = hit.stop & (hit.fraction < fraction)
        if not win.any():
            continue
        code[win] = REASON_CODE[ev.reason]
        fraction[win] = hit.fraction[win]
        partner[win] = ev.stops_partner
        if hit.points is not None:
            if points is None:
                points = ctx.start + np.clip(fraction, 0.0, 1.0)[:, None] * (ctx.end - ctx.start)
            points[win] = hit.points[win]
        elif points is not None:
            points[win] = ctx.start[win] + fraction[win, None] * (ctx.end[win] - ctx.start[win])
    return code, fraction, points, partner


def _context(heads, start, end, start_vel, vel, length, step, steps, positions) -> StepContext:
    seg = end - start
    return StepContext(
        heads=heads,
        start=start,
        end=end,
        start_velocity=start_vel,
        velocity=vel,
        speed=np.sqrt(row_sqnorm(vel)),
        length=length,
        segment=np.sqrt(row_sqnorm(seg)),
        step=step,
        steps=steps,
        positions=positions,
    )


def trace_heads(
    velocity: Velocity,
    starts,
    signs,
    params: TraceParams,
    events: Sequence[Event],
    should_stop: Callable[[], bool] | None = None,
) -> HeadTraces:
    """Integrate M heads until every one has been stopped by an event.

    Parameters
    ----------
    velocity : callable
        ``(m, d) -> (m, d)``, called once per stage with every active head.
    starts : ndarray, shape (M, d)
        Start of each head (pairs: 2k forward, 2k+1 backward from seed k).
    signs : ndarray, shape (M,)
        +1 forward, -1 backward.
    params : TraceParams
    events : sequence of Event
        Checked after each accepted step (and once at the starts), in
        tie-breaking order; must include something that always ends a head
        (:class:`MaxSteps`).
    should_stop : callable, optional
        Polled every ``CHECK_EVERY`` steps; True raises :class:`TraceCancelled`.

    Returns
    -------
    HeadTraces
    """
    x = np.array(starts, dtype=float)
    M, d = x.shape
    sign = np.asarray(signs, dtype=float)
    u = np.asarray(velocity(x), dtype=float)
    if u.shape != x.shape:
        raise ValueError(f"velocity must return shape {x.shape}, got {u.shape}")
    positions = x.copy()
    reasons = np.full(M, -1)

    rec_head = [np.arange(M)]
    rec_pts = [x.copy()]
    rec_spd = [np.sqrt(row_sqnorm(u))]

    heads = np.arange(M)
    length = np.zeros(M)
    steps = np.zeros(M, dtype=np.intp)
    # The starts themselves: a zero-length step.
    code, _, _, _ = _resolve(events, _context(heads, x, x, u, u, length, length, steps, positions))
    reasons[code >= 0] = code[code >= 0]
    live = code < 0
    heads, x, u, sign, length, steps = (
        heads[live],
        x[live],
        u[live],
        sign[live],
        length[live],
        steps[live],
    )
    h = np.full(heads.shape[0], float(params.step))
    if params.max_turn is not None and heads.size:
        h = first_turn_steps(velocity, x, u, sign, params.max_turn, params.step)

    adaptive = params.method == "dopri5"
    max_step = params.resolved_max_step
    min_step = MIN_STEP_RATIO * params.step
    deferred = []  # positions in the concatenated records whose speed is unknown
    n_recorded = M
    iteration = 0
    while heads.size:
        iteration += 1
        if should_stop is not None and iteration % CHECK_EVERY == 0 and should_stop():
            raise TraceCancelled("streamline integration cancelled")
        if adaptive:
            out = dopri5_step(velocity, x, u, h, sign, params.rtol, params.atol, max_step)
        else:
            out = rk4_step(velocity, x, u, h, sign)
            if params.max_turn is not None:
                out = out._replace(
                    next_step=turn_limited_steps(u, out.velocity, h, params.max_turn, params.step)
                )
        n_act = heads.shape[0]
        acc = out.accepted
        all_acc = bool(acc.all())
        ia = None if all_acc else np.flatnonzero(acc)
        n_acc = n_act if all_acc else ia.shape[0]
        if all_acc:
            a_heads, a_start, a_end, a_len = heads, x, out.points, length
            a_u0, a_vel = u, out.velocity
        else:
            a_heads, a_start, a_end, a_len = heads[ia], x[ia], out.points[ia], length[ia]
            a_u0, a_vel = u[ia], out.velocity[ia]
        a_steps = steps + 1 if all_acc else steps[ia] + 1
        positions[a_heads] = a_end

        # Events on the accepted steps, then partners of partner-stopping hits.
        ctx = None
        cut_points = None
        if all_acc:
            ctx = _context(a_heads, a_start, a_end, a_u0, a_vel, a_len, h, a_steps, positions)
            act_code, act_frac, cut_points, partner = _resolve(events, ctx)
        else:
            act_code = np.full(n_act, -1)
            act_frac = np.ones(n_act)
            partner = np.zeros(0, dtype=bool)
            if n_acc:
                ctx = _context(
                    a_heads, a_start, a_end, a_u0, a_vel, a_len, h[ia], a_steps, positions
                )
                code, fraction, cut_points, partner = _resolve(events, ctx)
                act_code[ia] = code
                act_frac[ia] = fraction
        if partner.any():
            slot = np.full(M, -1)
            slot[heads] = np.arange(n_act)
            mates = slot[a_heads[partner] ^ 1]
            valid = mates >= 0
            mate_code = act_code[np.flatnonzero(partner) if all_acc else ia[partner]][valid]
            mates = mates[valid]
            free = act_code[mates] < 0
            act_code[mates[free]] = mate_code[free]
            act_frac[mates[free]] = 1.0
        if adaptive:
            collapse = (act_code < 0) & (out.next_step < min_step)
            act_code[collapse] = REASON_CODE["stagnation"]
        done = act_code >= 0

        # Record the vertices of the accepted steps.
        if n_acc:
            code = act_code if all_acc else act_code[ia]
            fraction = act_frac if all_acc else act_frac[ia]
            stopped = code >= 0
            keep_full = ~stopped | (fraction >= 1.0)
            if keep_full.all():
                rec_head.append(a_heads)
                rec_pts.append(a_end)
                rec_spd.append(ctx.speed)
                n_recorded += a_heads.shape[0]
            else:
                cut = stopped & (fraction > CUT_EPS) & (fraction < 1.0)
                new_vertex = keep_full | cut
                pts = a_end.copy()
                if cut.any():
                    if cut_points is None:
                        pts[cut] = a_start[cut] + fraction[cut, None] * (a_end[cut] - a_start[cut])
                    else:
                        pts[cut] = cut_points[cut]
                rec_head.append(a_heads[new_vertex])
                rec_pts.append(pts[new_vertex])
                rec_spd.append(np.where(cut, np.nan, ctx.speed)[new_vertex])
                cut_local = np.flatnonzero(cut[new_vertex])
                if cut_local.size:
                    deferred.append(n_recorded + cut_local)
                n_recorded += int(new_vertex.sum())
                final = np.where(new_vertex[:, None], pts, a_start)
                positions[a_heads[stopped]] = final[stopped]
        if done.any():
            reasons[heads[done]] = act_code[done]

        # Advance the survivors.
        if all_acc:
            x, u = out.points, out.velocity
            length = a_len + ctx.segment
            steps = a_steps
        else:
            x, u = out.points, out.velocity  # rejected rows are unchanged
            length = length.copy()
            length[ia] += ctx.segment if ctx is not None else 0.0
            steps = steps.copy()
            steps[ia] += 1
        h = out.next_step
        if done.any():
            keep = ~done
            heads, x, u, sign, h = heads[keep], x[keep], u[keep], sign[keep], h[keep]
            length, steps = length[keep], steps[keep]

    head = np.concatenate(rec_head)
    pts = np.concatenate(rec_pts)
    spd = np.concatenate(rec_spd)
    if deferred:
        idx = np.concatenate(deferred)
        vel = np.asarray(velocity(pts[idx]), dtype=float)
        spd[idx] = np.sqrt(row_sqnorm(vel))
    order = np.argsort(head, kind="stable")
    counts = np.bincount(head, minlength=M)
    offsets = np.zeros(M + 1, dtype=np.intp)
    np.cumsum(counts, out=offsets[1:])
    return HeadTraces(offsets, pts[order], spd[order], reasons)


def join_heads(traces: HeadTraces, seeds, which=None) -> list[Streamline]:
    """Join the two heads of every seed into a :class:`Streamline`.

    Parameters
    ----------
    traces : HeadTraces
        Of ``2 K`` heads (2k forward, 2k+1 backward).
    seeds : ndarray, shape (K, d)
    which : sequence of int, optional
        Seeds to join (default all), in the order wanted.

    Returns
    -------
    list of Streamline
        In seed order (or the order of ``which``).
    """
    off = traces.offsets
    pts, spd, reasons = traces.points, traces.speeds, traces.reasons
    loop = REASON_CODE["loop"]
    lines = []
    for k in range(seeds.shape[0]) if which is None else which:
        f0, f1 = off[2 * k], off[2 * k + 1]
        b0, b1 = off[2 * k + 1], off[2 * k + 2]
        closed = bool(reasons[2 * k] == loop or reasons[2 * k + 1] == loop)
        back_p = pts[b0 + 1 : b1][::-1]
        back_s = spd[b0 + 1 : b1][::-1]
        parts_p = [back_p, pts[f0:f1]]
        parts_s = [back_s, spd[f0:f1]]
        if closed:
            first = b1 - 1 if b1 - b0 > 1 else f0
            parts_p.append(pts[first : first + 1])
            parts_s.append(spd[first : first + 1])
        points = np.concatenate(parts_p)
        speeds = np.concatenate(parts_s)
        points.setflags(write=False)
        speeds.setflags(write=False)
        seed = np.array(seeds[k], dtype=float)
        seed.setflags(write=False)
        lines.append(
            Streamline(
                points=points,
                speeds=speeds,
                seed=seed,
                seed_index=int(back_p.shape[0]),
                stop_forward=REASONS[reasons[2 * k]],
                stop_backward=REASONS[reasons[2 * k + 1]],
                closed=closed,
            )
        )
    return lines
