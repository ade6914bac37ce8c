"""``/api/streamlines``: trace the field of a scene document."""

from fastapi import APIRouter, status

from app.core.dependencies import SettingsDep
from app.core.json_limits import scene_body_limit
from app.core.limited_body import body_limited_route
from app.models.errors import ErrorPublic
from app.models.streamlines import PolylinePublic, StreamlinesPublic, StreamlinesRequest
from app.services import streamlines

router = APIRouter(
    prefix="/streamlines", tags=["streamlines"], route_class=body_limited_route(scene_body_limit)
)


@router.post(
    "",
    response_model=StreamlinesPublic,
    summary="Trace streamlines of a scene",
    responses={
        status.HTTP_413_REQUEST_ENTITY_TOO_LARGE: {"model": ErrorPublic},
        status.HTTP_422_UNPROCESSABLE_ENTITY: {"model": ErrorPublic},
    },
)
def create_streamlines(body: StreamlinesRequest, settings: SettingsDep) -> StreamlinesPublic:
    """Solve the scene's constraints (if any) and trace up to ``maxLines`` streamlines.

    A plain ``def`` endpoint: FastAPI runs it in the thread pool, off the event loop.
    An invalid scene answers 422 with ``detail.path`` pointing into the request body.
    """
    result = streamlines.trace(body, settings)
    lines = [
        PolylinePublic(points=line.points.tolist(), speeds=line.speeds.tolist())
        for line in result.lines
    ]
    return StreamlinesPublic(lines=lines, warnings=list(result.warnings), solve=result.solve_report)
