"""``/api/presets``: the preset library; ``/p/{id}``: share links to the editor.

Plain ``def`` endpoints: FastAPI runs them in its thread pool, so database work never
blocks the event loop.  Every scene is validated on the way in (422 at the JSON
pointer of the first problem) and migrated to the current ``schemaVersion`` on the
way out.
"""

from typing import Annotated, Any, Literal

from fastapi import APIRouter, Path, Query, Request, Response, status
from fastapi.responses import HTMLResponse

from app.core.dependencies import SettingsDep, StoreDep, store_for, store_lifespan
from app.core.errors import error_response
from app.core.frontend import editor_page
from app.core.limited_body import body_limited_route
from app.models.errors import ErrorPublic
from app.models.presets import (
    PresetCreate,
    PresetDuplicate,
    PresetPagePublic,
    PresetPublic,
    PresetSummaryPublic,
    PresetUpdate,
    PresetVersionCreate,
    PresetVersionListPublic,
    PresetVersionPublic,
    PresetVersionSummaryPublic,
)
from app.services import presets
from app.services.preset_content import request_body_limit
from app.services.presets import ID_PATTERN, OpenedPreset
from app.store import PresetRecord, VersionSummary

SHARE_PREFIX = "/p"
PRESETS_PREFIX = "/api/presets"
NOT_FOUND_HTML = (
    "<!doctype html><title>Preset not found - Jetfield</title>"
    "<p>No preset is shared at this link. It may have been deleted.</p>"
    '<p><a href="/">Open the editor</a></p>'
)

PresetId = Annotated[str, Path(pattern=ID_PATTERN, description="The preset's share id.")]
VersionNumber = Annotated[int, Path(ge=1, description="Version number, from 1.")]

_ERRORS: dict[int | str, dict[str, Any]] = {
    status.HTTP_404_NOT_FOUND: {"model": ErrorPublic, "description": "No such preset or version."},
    status.HTTP_422_UNPROCESSABLE_ENTITY: {
        "model": ErrorPublic,
        "description": "Invalid body or scene.",
    },
}
_WRITE_ERRORS = {
    **_ERRORS,
    status.HTTP_413_REQUEST_ENTITY_TOO_LARGE: {
        "model": ErrorPublic,
        "description": "Scene or thumbnail too large.",
    },
}
_READ_ERRORS = {
    **_ERRORS,
    status.HTTP_409_CONFLICT: {
        "model": ErrorPublic,
        "description": "Stored scene is newer than this server.",
    },
}

router = APIRouter(
    prefix="/presets",
    tags=["presets"],
    route_class=body_limited_route(request_body_limit),
    lifespan=store_lifespan,
)
share_router = APIRouter(prefix=SHARE_PREFIX, include_in_schema=False)


# --------------------------------------------------------------------------- mapping


def _share_url(preset_id: str, version: int | None = None) -> str:
    return f"{SHARE_PREFIX}/{preset_id}" + ("" if version is None else f"?v={version}")


def _thumbnail_url(preset_id: str, version: int | None = None) -> str:
    if version is None:
        return f"{PRESETS_PREFIX}/{preset_id}/thumbnail.png"
    return f"{PRESETS_PREFIX}/{preset_id}/versions/{version}/thumbnail.png"


def _summary_fields(preset: PresetRecord) -> dict[str, Any]:
    return {
        "id": preset.id,
        "name": preset.name,
        "description": preset.description,
        "author": preset.author,
        "tags": list(preset.tags),
        "created_at": preset.created_at,
        "updated_at": preset.updated_at,
        "current_version": preset.current_version,
        "share_url": _share_url(preset.id),
        "thumbnail_url": _thumbnail_url(preset.id) if preset.has_thumbnail else None,
    }


def _summary(preset: PresetRecord) -> PresetSummaryPublic:
    return PresetSummaryPublic(**_summary_fields(preset))


def _version_summary(summary: VersionSummary) -> PresetVersionSummaryPublic:
    return PresetVersionSummaryPublic(
        version=summary.version,
        schema_version=summary.schema_version,
        created_at=summary.created_at,
        share_url=_share_url(summary.preset_id, summary.version),
        thumbnail_url=_thumbnail_url(summary.preset_id, summary.version)
        if summary.has_thumbnail
        else None,
    )


def _preset_public(opened: OpenedPreset) -> PresetPublic:
    preset, version = opened.preset, opened.version
    return PresetPublic(
        **_summary_fields(preset),
        version=PresetVersionPublic(
            version=version.version,
            schema_version=version.schema_version,
            created_at=version.created_at,
            share_url=_share_url(preset.id, version.version),
            thumbnail_url=_thumbnail_url(preset.id, version.version)
            if version.thumbnail is not None
            else None,
            scene=opened.scene.document,
            migrated_from=opened.scene.migrated_from,
        ),
    )


# --------------------------------------------------------------------------- routes


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=PresetPublic,
    summary="Save a new preset",
    responses=_WRITE_ERRORS,
)
def create_preset(body: PresetCreate, store: StoreDep, settings: SettingsDep) -> PresetPublic:
    """Save a scene as a new preset (version 1); the answer holds its share id and URL."""
    opened = presets.create(
        store,
        settings,
        name=body.name,
        description=body.description,
        author=body.author,
        tags=body.tags,
        scene=body.scene,
        thumbnail=body.thumbnail,
    )
    return _preset_public(opened)


@router.get(
    "", response_model=PresetPagePublic, summary="List and search presets", responses=_ERRORS
)
def list_presets(
    store: StoreDep,
    q: Annotated[
        str | None, Query(max_length=200, description="Part of the name (case-insensitive).")
    ] = None,
    tag: Annotated[
        str | None, Query(max_length=40, description="Only presets with this tag.")
    ] = None,
    sort: Annotated[
        Literal["updated", "created", "name"], Query(description="Sort key.")
    ] = "updated",
    order: Annotated[Literal["desc", "asc"], Query(description="Sort direction.")] = "desc",
    limit: Annotated[int, Query(ge=1, le=100, description="Page size.")] = 20,
    offset: Annotated[int, Query(ge=0, description="Presets to skip.")] = 0,
) -> PresetPagePublic:
    """Presets whose name contains ``q`` and that carry ``tag``, newest first by default."""
    page = presets.search(
        store,
        query=q,
        tag=tag,
        sort=sort,
        descending=order == "desc",
        limit=limit,
        offset=offset,
    )
    return PresetPagePublic(
        items=[_summary(p) for p in page.items],
        total=page.total,
        limit=page.limit,
        offset=page.offset,
    )


@router.get(
    "/{preset_id}", response_model=PresetPublic, summary="Open a preset", responses=_READ_ERRORS
)
def read_preset(preset_id: PresetId, store: StoreDep) -> PresetPublic:
    """The preset with its latest version."""
    return _preset_public(presets.open_version(store, preset_id, None))


@router.patch(
    "/{preset_id}",
    response_model=PresetSummaryPublic,
    summary="Rename a preset or change its description or tags",
    responses=_WRITE_ERRORS,
)
def update_preset(
    preset_id: PresetId, body: PresetUpdate, store: StoreDep, settings: SettingsDep
) -> PresetSummaryPublic:
    """Change the metadata; versions are untouched (a rename is not a new version)."""
    preset = presets.update(
        store, settings, preset_id, name=body.name, description=body.description, tags=body.tags
    )
    return _summary(preset)


@router.delete(
    "/{preset_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Delete a preset",
    responses=_ERRORS,
)
def delete_preset(preset_id: PresetId, store: StoreDep) -> Response:
    """Delete the preset and all its versions; its share link stops working."""
    presets.delete(store, preset_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.post(
    "/{preset_id}/duplicate",
    status_code=status.HTTP_201_CREATED,
    response_model=PresetPublic,
    summary="Duplicate a preset",
    responses=_WRITE_ERRORS,
)
def duplicate_preset(
    preset_id: PresetId, store: StoreDep, settings: SettingsDep, body: PresetDuplicate | None = None
) -> PresetPublic:
    """Copy one version (default: the latest) into a new preset with a new share id."""
    body = body or PresetDuplicate()
    opened = presets.duplicate(
        store, settings, preset_id, name=body.name, version=body.version, author=body.author
    )
    return _preset_public(opened)


@router.get(
    "/{preset_id}/versions",
    response_model=PresetVersionListPublic,
    summary="List a preset's versions",
    responses=_ERRORS,
)
def list_versions(preset_id: PresetId, store: StoreDep) -> PresetVersionListPublic:
    """Every saved version, oldest first."""
    versions = presets.versions(store, preset_id)
    return PresetVersionListPublic(items=[_version_summary(v) for v in versions])


@router.post(
    "/{preset_id}/versions",
    status_code=status.HTTP_201_CREATED,
    response_model=PresetPublic,
    summary="Save a new version of a preset",
    responses=_WRITE_ERRORS,
)
def create_version(
    preset_id: PresetId, body: PresetVersionCreate, store: StoreDep, settings: SettingsDep
) -> PresetPublic:
    """Save the scene as the preset's next version; earlier versions are kept."""
    opened = presets.add_version(
        store, settings, preset_id, scene=body.scene, thumbnail=body.thumbnail
    )
    return _preset_public(opened)


@router.get(
    "/{preset_id}/versions/{version}",
    response_model=PresetPublic,
    summary="Open one version of a preset",
    responses=_READ_ERRORS,
)
def read_version(preset_id: PresetId, version: VersionNumber, store: StoreDep) -> PresetPublic:
    """The preset with the given version's scene."""
    return _preset_public(presets.open_version(store, preset_id, version))


_PNG_RESPONSE: dict[int | str, dict[str, Any]] = {
    status.HTTP_200_OK: {"content": {"image/png": {}}, "description": "PNG image."},
    status.HTTP_404_NOT_FOUND: {
        "model": ErrorPublic,
        "description": "No such preset, version or thumbnail.",
    },
}


def _png(image: bytes, cache: str) -> Response:
    return Response(image, media_type="image/png", headers={"Cache-Control": cache})


@router.get(
    "/{preset_id}/thumbnail.png",
    response_class=Response,
    summary="Thumbnail of the latest version",
    responses=_PNG_RESPONSE,
)
def read_thumbnail(preset_id: PresetId, store: StoreDep) -> Response:
    """The latest version's PNG thumbnail."""
    return _png(presets.thumbnail(store, preset_id, None), "no-cache")


@router.get(
    "/{preset_id}/versions/{version}/thumbnail.png",
    response_class=Response,
    summary="Thumbnail of one version",
    responses=_PNG_RESPONSE,
)
def read_version_thumbnail(
    preset_id: PresetId, version: VersionNumber, store: StoreDep
) -> Response:
    """A version's PNG thumbnail (versions never change, so it may be cached for good)."""
    image = presets.thumbnail(store, preset_id, version)
    return _png(image, "public, max-age=31536000, immutable")


# --------------------------------------------------------------------------- share links


def _wants_html(request: Request) -> bool:
    return "text/html" in request.headers.get("accept", "")


@share_router.get("/{preset_id}", response_class=HTMLResponse)
def open_share_link(
    request: Request, preset_id: str, settings: SettingsDep, v: int | None = None
) -> Response:
    """The editor page for a shared preset (it reads the id and ``?v=`` from its URL).

    404 (an HTML page for browsers, the JSON error otherwise) when the preset or the
    version does not exist.
    """
    problem = presets.share_link_problem(
        lambda: store_for(request.app, settings), preset_id, version=v
    )
    if problem is not None:
        if _wants_html(request):
            return HTMLResponse(NOT_FOUND_HTML, status_code=status.HTTP_404_NOT_FOUND)
        return error_response(status.HTTP_404_NOT_FOUND, "", problem)
    return editor_page(settings.frontend_dist)
