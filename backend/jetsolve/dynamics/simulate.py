"""Integrating the jet-particle dynamics: RK4 steps, blending toward target momenta, warnings.

Blending (thesis 4.3, 4.7) keeps long runs near a design: after each step
p <- (1 - b) p + b p_target, so b = 0 is the free Hamiltonian motion and b = 1 holds every
momentum at its target (the particles then follow the targets' flow). Particles that close in
(nearer than half a sigma) or momenta that grow many times over are reported as warnings: that is
where the free motion blows up (thesis Figures 4.10-4.11).

Each particle also carries its Jacobian Q (d x d, Q(0) = I, thesis eq. 3.13): Q' = G Q with
G = grad u at the particle, the gradient the rates already give for mu', integrated in the same
RK4 stages. Q is not blended: it is the flow map's derivative along the particle's path.

The sums run compiled (``_rates_compiled``) unless ``backend="numpy"`` asks for the dense
reference of ``hamiltonian`` (the tests run both and compare).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from jetsolve.dynamics._rates_compiled import compiled_energy, compiled_rates
from jetsolve.dynamics.hamiltonian import JetState, energy, rates
from jetsolve.errors import Cancelled

__all__ = [
    "BACKENDS",
    "CLOSE_IN",
    "GROWTH",
    "Trajectory",
    "simulate",
    "state_from_field",
    "write_trajectory",
]

#: ``simulate(backend=...)``: the compiled sums, or the numpy reference.
BACKENDS = {"numba": (compiled_rates, compiled_energy), "numpy": (rates, energy)}

#: Pairs nearer than this many sigma are reported.
CLOSE_IN = 0.5
#: Momenta that grow past this many times their largest start are reported.
GROWTH = 100.0


@dataclass
class Trajectory:
    """Every step of a run: F = steps + 1 frames, the start included."""

    t: np.ndarray  # (F,)
    q: np.ndarray  # (F, n, d)
    p: np.ndarray  # (F, n, d)
    mu: np.ndarray  # (F, n, d, d)
    Q: np.ndarray  # (F, n, d, d): each particle's Jacobian, I at the start
    energy: np.ndarray  # (F,)
    sigma: float
    a: float
    blend: float
    warnings: list[str] = field(default_factory=list)

    @property
    def energy_drift(self) -> float:
        """Largest |H(t) - H(0)| / |H(0)| over the run (0 for a field with no energy)."""
        h0 = self.energy[0]
        return float(np.abs(self.energy - h0).max() / abs(h0)) if h0 else 0.0

    def report(self) -> dict:
        return {
            "frames": int(self.t.size),
            "duration": float(self.t[-1] - self.t[0]),
            "particles": int(self.q.shape[1]),
            "blend": self.blend,
            "energy": {
                "start": float(self.energy[0]),
                "end": float(self.energy[-1]),
                "relativeDrift": self.energy_drift,
            },
            "warnings": list(self.warnings),
        }


def state_from_field(jet_field) -> JetState:
    """The free particles of a solved field (a :class:`JetField`) as a dynamics state."""
    sigma = np.asarray(jet_field.sigma, dtype=float)
    if sigma.size and not np.allclose(sigma, sigma.flat[0], rtol=1e-12, atol=0):
        raise ValueError(
            "the dynamics needs one shared sigma; this scene's particles have sigma from "
            f"{sigma.min():g} to {sigma.max():g}"
        )
    mu = (
        jet_field.mu
        if jet_field.mu is not None
        else np.zeros((jet_field.n, jet_field.dim, jet_field.dim))
    )
    return JetState(jet_field.positions, jet_field.momenta, mu, float(sigma.flat[0]), jet_field.a)


def _rk4(state: JetState, jac: np.ndarray, dt: float, rates_of):
    """One RK4 step of the state and of the Jacobians ``jac`` (n, d, d), Q' = grad u Q: the next
    state, the next Jacobians, and the rates at ``state`` (its energy comes from them)."""

    def shifted(r, h):
        return JetState(
            state.q + h * r.dq, state.p + h * r.dp, state.mu + h * r.dmu, state.sigma, state.a
        )

    k1 = rates_of(state)
    j1 = k1.grad @ jac
    k2 = rates_of(shifted(k1, 0.5 * dt))
    j2 = k2.grad @ (jac + 0.5 * dt * j1)
    k3 = rates_of(shifted(k2, 0.5 * dt))
    j3 = k3.grad @ (jac + 0.5 * dt * j2)
    k4 = rates_of(shifted(k3, dt))
    j4 = k4.grad @ (jac + dt * j3)

    def combine(name):
        parts = [getattr(k, name) for k in (k1, k2, k3, k4)]
        return dt / 6.0 * (parts[0] + 2.0 * parts[1] + 2.0 * parts[2] + parts[3])

    nxt = JetState(
        state.q + combine("dq"),
        state.p + combine("dp"),
        state.mu + combine("dmu"),
        state.sigma,
        state.a,
    )
    return nxt, jac + dt / 6.0 * (j1 + 2.0 * j2 + 2.0 * j3 + j4), k1


def _energy_from_rates(state: JetState, r) -> float:
    """H = 1/2 sum_a (p_a . u(q_a) + mu_a : grad u(q_a)), with u = dq and grad u of ``r``."""
    return 0.5 * float(
        np.einsum("ai,ai->", state.p, r.dq) + np.einsum("ail,ail->", state.mu, r.grad)
    )


def _closest_pair(q: np.ndarray) -> tuple[float, int, int]:
    n = q.shape[0]
    if n < 2:
        return np.inf, -1, -1
    dist = np.linalg.norm(q[:, None, :] - q[None, :, :], axis=-1)
    dist[np.diag_indices(n)] = np.inf
    a, b = np.unravel_index(np.argmin(dist), dist.shape)
    return float(dist[a, b]), int(a), int(b)


def simulate(
    state: JetState,
    duration: float,
    steps: int,
    *,
    blend: float = 0.0,
    target_momenta=None,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
    backend: str = "numba",
) -> Trajectory:
    """Run the dynamics for ``duration`` in ``steps`` RK4 steps; every step is kept.

    Parameters
    ----------
    blend : float in [0, 1]
        Pull of the momenta toward ``target_momenta`` after each step (0: free motion).
    target_momenta : array_like (n, d), optional
        Default: the starting momenta (the designed state).
    backend : "numba" or "numpy"
        The compiled sums or the dense numpy reference.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
    rates_of, energy_of = BACKENDS[backend]
    if not np.isfinite(duration) or duration < 0:
        raise ValueError(f"duration must be a finite number >= 0, got {duration}")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    if not (0.0 <= blend <= 1.0):
        raise ValueError(f"blend must be between 0 and 1, got {blend}")
    steps = int(steps)
    target = state.p.copy() if target_momenta is None else np.asarray(target_momenta, float)
    if target.shape != state.p.shape:
        raise ValueError(f"target momenta must have shape {state.p.shape}, got {target.shape}")
    dt = float(duration) / steps
    frames = [state]
    jacobians = [np.broadcast_to(np.eye(state.dim), state.mu.shape).copy()]
    warnings: list[str] = []
    p_scale = max(
        float(np.abs(state.p).max(initial=0.0)),
        float(np.abs(state.mu).max(initial=0.0) / state.sigma),
        1e-300,
    )
    warned_close = warned_growth = False
    energies = []
    for k in range(1, steps + 1):
        if should_stop is not None and should_stop():
            raise Cancelled("the simulation was cancelled")
        nxt, jac, start_rates = _rk4(frames[-1], jacobians[-1], dt, rates_of)
        energies.append(_energy_from_rates(frames[-1], start_rates))
        if blend:
            nxt = JetState(nxt.q, (1.0 - blend) * nxt.p + blend * target, nxt.mu, nxt.sigma, nxt.a)
        if not all(np.all(np.isfinite(v)) for v in (nxt.p, nxt.q, jac)):
            raise ValueError(
                f"the motion blew up at step {k} (t = {k * dt:g}): particles closed in; "
                "use more steps, a blend toward the targets or fewer, farther particles"
            )
        frames.append(nxt)
        jacobians.append(jac)
        dist, a, b = _closest_pair(nxt.q)
        if not warned_close and dist < CLOSE_IN * state.sigma:
            warnings.append(
                f"particles {a} and {b} closed in to {dist / state.sigma:.2f} sigma at "
                f"t = {k * dt:g}: their momenta can blow up (blend toward targets to hold them)"
            )
            warned_close = True
        if not warned_growth and np.abs(nxt.p).max() > GROWTH * p_scale:
            warnings.append(f"momenta grew more than {GROWTH:g} times by t = {k * dt:g}")
            warned_growth = True
        if progress is not None:
            progress(k / steps)
    return Trajectory(
        t=np.arange(steps + 1) * dt,
        q=np.stack([f.q for f in frames]),
        p=np.stack([f.p for f in frames]),
        mu=np.stack([f.mu for f in frames]),
        Q=np.stack(jacobians),
        energy=np.array(energies + [energy_of(frames[-1])]),
        sigma=state.sigma,
        a=state.a,
        blend=float(blend),
        warnings=warnings,
    )


def write_trajectory(path, trajectory: Trajectory) -> None:
    """NPZ with ``t`` (F,), ``q``/``p`` (F, n, d), ``mu`` (F, n, d, d), ``energy`` (F,),
    ``sigma`` (n,), ``a`` and ``Q`` (F, n, d, d), each particle's Jacobian."""
    n = trajectory.q.shape[1]
    with Path(path).open("wb") as out:
        np.savez(
            out,
            t=trajectory.t,
            q=trajectory.q,
            p=trajectory.p,
            mu=trajectory.mu,
            energy=trajectory.energy,
            sigma=np.full(n, trajectory.sigma),
            a=np.array(trajectory.a),
            Q=trajectory.Q,
        )
