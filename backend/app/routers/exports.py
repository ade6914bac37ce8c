"""``/api/exports``: sample a scene's field into a file (NPZ, FGA, VF, VDB, VTI) or a particle list.

Small grids and particle and line files are answered at once with the file
(``Content-Disposition: attachment``) and the export report as JSON in the
``X-Jetfield-Report`` header; bigger grids become a background job (202 with the job, poll
``/api/jobs/{id}``). VDB needs the OpenVDB binding: without it the answer is 503 with the
reason, and ``GET /api/exports/formats`` says so beforehand.
"""

import json

from fastapi import APIRouter, Response, status

from app.core.dependencies import JobManagerDep, SettingsDep
from app.core.json_limits import scene_body_limit
from app.core.limited_body import body_limited_route
from app.core.responses import job_accepted
from app.models.errors import ErrorPublic
from app.models.exports import ExportCreate, FormatsPublic, JobPublic
from app.services import exports
from app.services.exports import ExportFile

router = APIRouter(
    prefix="/exports", tags=["exports"], route_class=body_limited_route(scene_body_limit)
)

REPORT_HEADER = "X-Jetfield-Report"
#: Longest report header sent (servers and proxies limit header sizes).
MAX_REPORT_HEADER = 8000


@router.get(
    "/formats",
    response_model=FormatsPublic,
    summary="Export formats, host presets and VDB availability",
)
def list_formats() -> FormatsPublic:
    """What the Export dialog may offer.

    VDB is marked unavailable (with the reason) when the binding is missing.
    """
    return exports.formats()


def _report_header(report: dict) -> str:
    """The report as compact JSON; the solve part is dropped past ``MAX_REPORT_HEADER``."""
    text = json.dumps(report, separators=(",", ":"))
    if len(text) > MAX_REPORT_HEADER:
        text = json.dumps(
            {**{k: v for k, v in report.items() if k != "solve"}, "solveOmitted": True},
            separators=(",", ":"),
        )
    return text


@router.post(
    "",
    summary="Export a scene's field to a file (directly, or as a background job for big grids)",
    responses={
        status.HTTP_200_OK: {
            "description": "The file; the report is JSON in the X-Jetfield-Report header.",
            "content": {"application/octet-stream": {}},
        },
        status.HTTP_202_ACCEPTED: {
            "model": JobPublic,
            "description": "A background job was started.",
        },
        status.HTTP_413_REQUEST_ENTITY_TOO_LARGE: {"model": ErrorPublic},
        status.HTTP_422_UNPROCESSABLE_ENTITY: {"model": ErrorPublic},
        status.HTTP_429_TOO_MANY_REQUESTS: {"model": ErrorPublic},
        status.HTTP_503_SERVICE_UNAVAILABLE: {"model": ErrorPublic},
    },
)
def create_export(body: ExportCreate, settings: SettingsDep, jobs: JobManagerDep) -> Response:
    """Solve the scene, then sample and write it; plain ``def``: runs in the thread pool."""
    done = exports.export(body, settings, jobs)
    if not isinstance(done, ExportFile):
        return job_accepted(done)
    headers = {
        "Content-Disposition": f'attachment; filename="{done.filename}"',
        REPORT_HEADER: _report_header(done.report),
    }
    return Response(content=done.content, media_type=done.media_type, headers=headers)
