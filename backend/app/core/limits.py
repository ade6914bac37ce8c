"""Particle-count limits, the same for every endpoint that takes a scene.

A constrained particle (``targetVelocity``) costs a share of a solve, a free one
(``momentum`` given) only its evaluation: a field projected onto particles holds tens of
thousands of free particles and must still open, trace, save and export. So the two are
limited apart (``max_particles`` and ``max_free_particles``).
"""

from __future__ import annotations

from typing import Any

from app.core.errors import Invalid
from app.core.settings import Settings


def particle_count_problem(particles: Any, max_constrained: int, max_total: int) -> str | None:
    """Why ``particles`` (a scene document's list) is over a limit, or None.

    Anything that is not a list of objects is left to the scene's own validation.
    """
    if not isinstance(particles, list):
        return None
    if len(particles) > max_total:
        return f"a scene may hold at most {max_total} particles, got {len(particles)}"
    constrained = sum(1 for p in particles if isinstance(p, dict) and "momentum" not in p)
    if constrained > max_constrained:
        return (
            f"a scene may hold at most {max_constrained} constrained particles "
            f"(with targetVelocity, solved), got {constrained}; "
            f"free particles (momentum given) may number up to {max_total}"
        )
    return None


def check_particle_count(scene: dict, settings: Settings, path: str = "/scene/particles") -> None:
    """Raise :class:`Invalid` at ``path`` when ``scene`` holds more particles than allowed."""
    problem = particle_count_problem(
        scene.get("particles"), settings.max_particles, settings.max_free_particles
    )
    if problem:
        raise Invalid(problem, path=path)
