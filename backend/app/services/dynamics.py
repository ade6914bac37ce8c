"""A run of the jet-particle dynamics for the editor's player: solve, simulate, every frame back.

The work of a run grows with particles^2 x steps and its answer with particles x frames, so both
are bounded (``MAX_PAIR_STEPS``, ``MAX_PARTICLE_FRAMES``); a refusal names the field to change.
"""

from __future__ import annotations

import numpy as np

from app.core.errors import Invalid
from app.core.limits import check_particle_count
from app.core.settings import Settings
from app.models.dynamics import DynamicsCreate, DynamicsPublic, EnergyPublic
from jetsolve import SceneError, SceneSolution, Trajectory, simulate, solve_scene, state_from_field

#: Most particle pairs times RK4 steps of one run (100 particles: 1000 steps).
MAX_PAIR_STEPS = 10_000_000
#: Most particles times frames of one answer (its size).
MAX_PARTICLE_FRAMES = 100_000


def solve_for_motion(scene: dict, settings: Settings, path: str = "/scene") -> SceneSolution:
    """The solved scene; :class:`Invalid` at ``path`` + the scene's own path when refused."""
    check_particle_count(scene, settings, path=path + "/particles")
    try:
        return solve_scene(scene, max_constrained=settings.max_particles)
    except SceneError as exc:
        raise Invalid(exc.message, path=path + exc.path) from exc


def state_of(solution: SceneSolution, path: str = "/scene"):
    """The solved particles as a dynamics state (refused at ``path`` when sigma is not shared)."""
    if solution.field.n == 0:
        raise Invalid("the scene has no particles to move", path=path + "/particles")
    try:
        return state_from_field(solution.field)
    except ValueError as exc:
        raise Invalid(str(exc), path=path + "/particles") from exc


def _check_size(n: int, steps: int) -> None:
    if n * n * steps > MAX_PAIR_STEPS:
        raise Invalid(
            f"{n} particles over {steps} steps is too much work for one run (particles^2 x steps "
            f"at most {MAX_PAIR_STEPS:g}): use at most {max(1, MAX_PAIR_STEPS // (n * n))} steps",
            path="/steps",
        )
    if n * (steps + 1) > MAX_PARTICLE_FRAMES:
        raise Invalid(
            f"{n} particles x {steps + 1} frames is too large an answer (at most "
            f"{MAX_PARTICLE_FRAMES}): use at most {max(1, MAX_PARTICLE_FRAMES // n - 1)} steps",
            path="/steps",
        )


def _public(run: Trajectory, include_q: bool) -> DynamicsPublic:
    report = run.report()["energy"]
    return DynamicsPublic(
        t=run.t.tolist(),
        q=run.q.tolist(),
        p=run.p.tolist(),
        mu=run.mu.tolist(),
        Q=run.Q.tolist() if include_q else None,
        energy=run.energy.tolist(),
        sigma=run.sigma,
        a=run.a,
        blend=run.blend,
        energy_summary=EnergyPublic(
            start=report["start"], end=report["end"], relative_drift=report["relativeDrift"]
        ),
        warnings=run.warnings,
    )


def run_dynamics(body: DynamicsCreate, settings: Settings) -> DynamicsPublic:
    """Solve the scene and run its particles for ``body.duration`` in ``body.steps`` steps."""
    state = state_of(solve_for_motion(body.scene, settings))
    _check_size(state.n, body.steps)
    try:
        run = simulate(state, body.duration, body.steps, blend=body.blend)
    except ValueError as exc:  # the motion blew up: say when, and what helps
        raise Invalid(str(exc), path="/steps") from exc
    if not all(np.all(np.isfinite(v)) for v in (run.energy, run.mu, run.Q)):
        raise Invalid("the motion blew up: use more steps or a blend", path="/steps")
    return _public(run, body.include_q)
