"""``/api/gallery``: the built-in presets (``examples/*.json``) with streamline thumbnails."""

from typing import Annotated, Any

from fastapi import APIRouter, Path, Request, Response, status

from app.core.dependencies import SettingsDep
from app.models.errors import ErrorPublic
from app.models.presets import GalleryItemPublic, GalleryPublic, GalleryScenePublic
from app.services import gallery
from app.services.gallery import GalleryEntry

router = APIRouter(prefix="/gallery", tags=["gallery"])

GALLERY_PREFIX = "/api/gallery"
Slug = Annotated[
    str, Path(pattern=r"^[A-Za-z0-9_.-]{1,80}$", description="File name without .json.")
]
_NOT_FOUND: dict[int | str, dict[str, Any]] = {
    status.HTTP_404_NOT_FOUND: {
        "model": ErrorPublic,
        "description": "No built-in preset of that name.",
    }
}


def _item_fields(entry: GalleryEntry) -> dict[str, Any]:
    return {
        "slug": entry.slug,
        "name": entry.name,
        "description": entry.description,
        "dim": entry.dim,
        "tags": list(entry.tags),
        "scene_url": f"{GALLERY_PREFIX}/{entry.slug}",
        "thumbnail_url": f"{GALLERY_PREFIX}/{entry.slug}/thumbnail.png?v={entry.digest[:12]}",
    }


@router.get("", response_model=GalleryPublic, summary="List the built-in presets")
def list_gallery(settings: SettingsDep) -> GalleryPublic:
    """Name, description, dimension and tags of every built-in preset, sorted by name."""
    entries = gallery.load_gallery(settings.examples_dir)
    return GalleryPublic(items=[GalleryItemPublic(**_item_fields(e)) for e in entries])


@router.get(
    "/{slug}",
    response_model=GalleryScenePublic,
    summary="Open a built-in preset",
    responses=_NOT_FOUND,
)
def read_gallery_scene(slug: Slug, settings: SettingsDep) -> GalleryScenePublic:
    """A built-in preset with its scene document (current schemaVersion)."""
    entry = gallery.find(settings.examples_dir, slug)
    return GalleryScenePublic(**_item_fields(entry), scene=entry.document)


@router.get(
    "/{slug}/thumbnail.png",
    response_class=Response,
    summary="Streamline picture of a built-in preset",
    responses={
        status.HTTP_200_OK: {"content": {"image/png": {}}, "description": "PNG image."},
        **_NOT_FOUND,
    },
)
def read_gallery_thumbnail(slug: Slug, settings: SettingsDep, request: Request) -> Response:
    """A small PNG of the field's streamlines (3D scenes seen from +z), rendered once and cached."""
    entry = gallery.find(settings.examples_dir, slug)
    etag = f'"{entry.digest}"'
    headers = {"ETag": etag, "Cache-Control": "public, max-age=3600"}
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=status.HTTP_304_NOT_MODIFIED, headers=headers)
    return Response(gallery.thumbnail(entry), media_type="image/png", headers=headers)
