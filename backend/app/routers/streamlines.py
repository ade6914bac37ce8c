"""``/api/streamlines``: trace the field of a scene document."""

from fastapi import APIRouter, status

from app.deps import SettingsDep
from app.errors import ApiError
from app.limits import particle_count_problem
from app.models.errors import ErrorPublic
from app.models.streamlines import (
    DEFAULT_MAX_LINES,
    PolylinePublic,
    StreamlinesPublic,
    StreamlinesRequest,
)
from app.settings import Settings
from jetsolve.errors import SceneError
from jetsolve.trace.scene_lines import streamlines_for_scene

router = APIRouter(prefix="/streamlines", tags=["streamlines"])


def _line_budget(body: StreamlinesRequest, settings: Settings) -> int:
    """The number of lines to trace; raises ApiError past the server's limits."""
    if body.max_lines is None:
        return min(DEFAULT_MAX_LINES, settings.max_lines)
    if body.max_lines > settings.max_lines:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY,
            "/maxLines",
            f"maxLines must be <= {settings.max_lines}, got {body.max_lines}",
        )
    return body.max_lines


def _check_particle_count(body: StreamlinesRequest, settings: Settings) -> None:
    problem = particle_count_problem(
        body.scene.get("particles"), settings.max_particles, settings.max_free_particles
    )
    if problem:
        raise ApiError(status.HTTP_422_UNPROCESSABLE_ENTITY, "/scene/particles", problem)


@router.post(
    "",
    response_model=StreamlinesPublic,
    summary="Trace streamlines of a scene",
    responses={status.HTTP_422_UNPROCESSABLE_ENTITY: {"model": ErrorPublic}},
)
def create_streamlines(body: StreamlinesRequest, settings: SettingsDep) -> StreamlinesPublic:
    """Solve the scene's constraints (if any) and trace up to ``maxLines`` streamlines.

    A plain ``def`` endpoint: FastAPI runs it in the thread pool, off the event loop.
    An invalid scene answers 422 with ``detail.path`` pointing into the request body.
    """
    max_lines = _line_budget(body, settings)
    _check_particle_count(body, settings)
    try:
        result = streamlines_for_scene(
            body.scene,
            max_lines=max_lines,
            seed=body.seed,
            max_steps=settings.max_steps,
            field=body.field,
            max_constrained=settings.max_particles,
        )
    except SceneError as exc:
        raise ApiError(
            status.HTTP_422_UNPROCESSABLE_ENTITY, "/scene" + exc.path, exc.message
        ) from exc
    lines = [
        PolylinePublic(points=line.points.tolist(), speeds=line.speeds.tolist())
        for line in result.lines
    ]
    return StreamlinesPublic(lines=lines, warnings=list(result.warnings), solve=result.solve_report)
