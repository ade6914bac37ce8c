"""``/api/health``: liveness."""

from fastapi import APIRouter

from app.models.health import HealthPublic

router = APIRouter(prefix="/health", tags=["health"])


@router.get("", response_model=HealthPublic, summary="Liveness check")
async def read_health() -> HealthPublic:
    """Answer ``{"status": "ok"}`` while the server is up."""
    return HealthPublic(status="ok")
