"""Streamlines of a scene document, within the server's limits (``/api/streamlines``)."""

from app.core.errors import Invalid
from app.core.limits import check_particle_count
from app.core.settings import Settings
from app.models.streamlines import DEFAULT_MAX_LINES, StreamlinesRequest
from jetsolve import SceneError, streamlines_for_scene


def line_budget(asked: int | None, settings: Settings) -> int:
    """The number of lines to trace; :class:`Invalid` past the server's limit."""
    if asked is None:
        return min(DEFAULT_MAX_LINES, settings.max_lines)
    if asked > settings.max_lines:
        raise Invalid(f"maxLines must be <= {settings.max_lines}, got {asked}", path="/maxLines")
    return asked


def trace(body: StreamlinesRequest, settings: Settings):
    """Solve the scene's constraints (if any) and trace its streamlines.

    Returns jetsolve's result (``lines``, ``warnings``, ``solve_report``). An invalid scene
    raises :class:`Invalid` at its pointer under ``/scene``.
    """
    max_lines = line_budget(body.max_lines, settings)
    check_particle_count(body.scene, settings)
    try:
        return streamlines_for_scene(
            body.scene,
            max_lines=max_lines,
            seed=body.seed,
            max_steps=settings.max_steps,
            field=body.field,
            max_constrained=settings.max_particles,
        )
    except SceneError as exc:
        raise Invalid(exc.message, path="/scene" + exc.path) from exc
