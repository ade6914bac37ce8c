"""``/api/jetz/scene``: a ``.jetz`` particle file (raw body) as a scene document to open."""

from typing import Any

from fastapi import APIRouter, Query, Request
from fastapi.concurrency import run_in_threadpool

from app.core.dependencies import SettingsDep
from app.core.limited_body import read_upload
from app.models.errors import ErrorPublic
from app.services import jetz_scenes

router = APIRouter(prefix="/jetz", tags=["jetz"])


@router.post(
    "/scene",
    responses={code: {"model": ErrorPublic} for code in (413, 422)},
    summary="Read a .jetz particle file (raw body) as a scene of free particles",
)
async def jetz_scene(
    request: Request,
    settings: SettingsDep,
    name: str = Query(default="", max_length=200, description="the file's name, shown back"),
) -> dict[str, Any]:
    body = await read_upload(request, jetz_scenes.MAX_JETZ_BYTES, "the .jetz file")
    return await run_in_threadpool(jetz_scenes.scene_of_jetz, body, name, settings)
