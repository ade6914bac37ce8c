"""``/api/presets``: the preset library; ``/p/{id}``: share links to the editor.

Plain ``def`` endpoints: FastAPI runs them in its thread pool, so database work never
blocks the event loop.  Every scene is validated on the way in (422 at the JSON
pointer of the first problem) and migrated to the current ``schemaVersion`` on the
way out.

Reads need only the id. Saving and duplicating answer the new preset's ``editToken`` once;
every change of a preset (rename, new version, publish, delete) takes it back as
``Authorization: Bearer <editToken>`` (:data:`app.core.dependencies.EditAuthorityDep`):
401 without a well-formed one, 403 when it is not the preset's.
"""

from typing import Annotated, Any, Literal

from fastapi import APIRouter, Path, Query, Request, Response, status
from fastapi.responses import HTMLResponse

from app.core.dependencies import (
    EditAuthorityDep,
    SettingsDep,
    StoreDep,
    store_for,
    store_lifespan,
)
from app.core.errors import error_response
from app.core.frontend import editor_page
from app.core.limited_body import body_limited_route
from app.core.number_limits import INT64_MAX
from app.models.errors import ErrorPublic
from app.models.presets import (
    PresetCreate,
    PresetCreatedPublic,
    PresetDuplicate,
    PresetOwnedPagePublic,
    PresetOwnedQuery,
    PresetPagePublic,
    PresetPublic,
    PresetPublication,
    PresetSummaryPublic,
    PresetUpdate,
    PresetVersionCreate,
    PresetVersionListPublic,
    PresetVersionPublic,
    PresetVersionSummaryPublic,
)
from app.services import presets
from app.services.preset_content import request_body_limit
from app.services.presets import ID_PATTERN, CreatedPreset, OpenedPreset
from app.store import PresetPage, PresetRecord, VersionSummary

SHARE_PREFIX = "/p"
PRESETS_PREFIX = "/api/presets"
NOT_FOUND_HTML = (
    "<!doctype html><title>Preset not found - Jetfield</title>"
    "<p>No preset is shared at this link. It may have been deleted.</p>"
    '<p><a href="/">Open the editor</a></p>'
)

PresetId = Annotated[str, Path(pattern=ID_PATTERN, description="The preset's share id.")]
VersionNumber = Annotated[int, Path(ge=1, le=INT64_MAX, description="Version number, from 1.")]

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
_AUTH_ERRORS: dict[int | str, dict[str, Any]] = {
    status.HTTP_401_UNAUTHORIZED: {
        "model": ErrorPublic,
        "description": "No edit token, or a malformed one (Authorization: Bearer <editToken>).",
        "headers": {"WWW-Authenticate": {"description": "Bearer", "schema": {"type": "string"}}},
    },
    status.HTTP_403_FORBIDDEN: {
        "model": ErrorPublic,
        "description": "The edit token is not this preset's, or the preset has no owner.",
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


def _page_fields(page: PresetPage) -> dict[str, Any]:
    return {
        "items": [_summary(p) for p in page.items],
        "total": page.total,
        "limit": page.limit,
        "offset": page.offset,
    }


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
        "published": preset.published,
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
    return PresetPublic(**_preset_fields(opened))


def _created_public(created: CreatedPreset) -> PresetCreatedPublic:
    return PresetCreatedPublic(**_preset_fields(created.opened), edit_token=created.edit_token)


def _preset_fields(opened: OpenedPreset) -> dict[str, Any]:
    preset, version = opened.preset, opened.version
    return dict(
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
    response_model=PresetCreatedPublic,
    summary="Save a new preset",
    responses=_WRITE_ERRORS,
)
def create_preset(
    body: PresetCreate, store: StoreDep, settings: SettingsDep
) -> PresetCreatedPublic:
    """Save a scene as a new preset (version 1); the answer holds its share id and URL, and
    its ``editToken``, answered this once."""
    created = presets.create(
        store,
        settings,
        name=body.name,
        description=body.description,
        author=body.author,
        tags=body.tags,
        scene=body.scene,
        thumbnail=body.thumbnail,
        published=body.published,
    )
    return _created_public(created)


SearchText = Annotated[
    str | None, Query(max_length=200, description="Part of the name (case-insensitive).")
]
SearchTag = Annotated[str | None, Query(max_length=40, description="Only presets with this tag.")]
SortKey = Annotated[Literal["updated", "created", "name"], Query(description="Sort key.")]
SortOrder = Annotated[Literal["desc", "asc"], Query(description="Sort direction.")]
PageSize = Annotated[int, Query(ge=1, le=100, description="Page size.")]
PageOffset = Annotated[int, Query(ge=0, le=INT64_MAX, description="Presets to skip.")]


@router.get(
    "",
    response_model=PresetPagePublic,
    summary="List and search the team library",
    responses=_ERRORS,
)
def list_presets(
    store: StoreDep,
    q: SearchText = None,
    tag: SearchTag = None,
    sort: SortKey = "updated",
    order: SortOrder = "desc",
    limit: PageSize = 20,
    offset: PageOffset = 0,
) -> PresetPagePublic:
    """Published presets whose name contains ``q`` and that carry ``tag``, newest first by
    default. A preset that is not published is not listed: its id and its owner find it."""
    page = presets.search(
        store,
        query=q,
        tag=tag,
        sort=sort,
        descending=order == "desc",
        limit=limit,
        offset=offset,
    )
    return PresetPagePublic(**_page_fields(page))


@router.post(
    "/owned",
    response_model=PresetOwnedPagePublic,
    summary="List the presets whose edit tokens the browser holds",
    responses=_ERRORS,
)
def list_owned_presets(
    body: PresetOwnedQuery,
    store: StoreDep,
    q: SearchText = None,
    tag: SearchTag = None,
    sort: SortKey = "updated",
    order: SortOrder = "desc",
    limit: PageSize = 20,
    offset: PageOffset = 0,
) -> PresetOwnedPagePublic:
    """The presets, published or not, whose token is among ``tokens`` (preset id -> edit
    token), searched and paged as the library is; ``unmatched`` names the ids that opened none.
    A POST, so that no token ever sits in a URL (logs, history, Referer)."""
    found = presets.owned(
        store,
        body.tokens,
        query=q,
        tag=tag,
        sort=sort,
        descending=order == "desc",
        limit=limit,
        offset=offset,
    )
    return PresetOwnedPagePublic(**_page_fields(found.page), unmatched=list(found.unmatched))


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
    responses={**_WRITE_ERRORS, **_AUTH_ERRORS},
)
def update_preset(
    preset_id: PresetId,
    body: PresetUpdate,
    store: StoreDep,
    settings: SettingsDep,
    authority: EditAuthorityDep,
) -> PresetSummaryPublic:
    """Change the metadata; versions are untouched (a rename is not a new version)."""
    preset = presets.update(
        store,
        settings,
        preset_id,
        authority,
        name=body.name,
        description=body.description,
        tags=body.tags,
    )
    return _summary(preset)


@router.put(
    "/{preset_id}/published",
    response_model=PresetSummaryPublic,
    summary="Publish a preset to the team library, or take it out",
    responses={**_WRITE_ERRORS, **_AUTH_ERRORS},
)
def publish_preset(
    preset_id: PresetId, body: PresetPublication, store: StoreDep, authority: EditAuthorityDep
) -> PresetSummaryPublic:
    """``{"published": true}`` lists the preset in ``GET /api/presets``; false takes it out
    (its id still opens it)."""
    return _summary(presets.publish(store, preset_id, authority, body.published))


@router.delete(
    "/{preset_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Delete a preset",
    responses={**_ERRORS, **_AUTH_ERRORS},
)
def delete_preset(preset_id: PresetId, store: StoreDep, authority: EditAuthorityDep) -> Response:
    """Delete the preset and all its versions; its share link stops working."""
    presets.delete(store, preset_id, authority)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.post(
    "/{preset_id}/duplicate",
    status_code=status.HTTP_201_CREATED,
    response_model=PresetCreatedPublic,
    summary="Duplicate a preset",
    responses=_WRITE_ERRORS,
)
def duplicate_preset(
    preset_id: PresetId, store: StoreDep, settings: SettingsDep, body: PresetDuplicate | None = None
) -> PresetCreatedPublic:
    """Copy one version (default: the latest) into a new preset with a new share id. Open to
    anyone with the id: the copy is the caller's, with its own ``editToken`` (answered once)."""
    body = body or PresetDuplicate()
    created = presets.duplicate(
        store, settings, preset_id, name=body.name, version=body.version, author=body.author
    )
    return _created_public(created)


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
    responses={**_WRITE_ERRORS, **_AUTH_ERRORS},
)
def create_version(
    preset_id: PresetId,
    body: PresetVersionCreate,
    store: StoreDep,
    settings: SettingsDep,
    authority: EditAuthorityDep,
) -> PresetPublic:
    """Save the scene as the preset's next version; earlier versions are kept."""
    opened = presets.add_version(
        store, settings, preset_id, authority, scene=body.scene, thumbnail=body.thumbnail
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
