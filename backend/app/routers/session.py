"""``/api/session``: the live editing session over a WebSocket.

Protocol: ``shared/schema/session.schema.json`` (JSON messages) and
``shared/schema/session-binary.md`` (streamline batches).
"""

from fastapi import APIRouter, WebSocket

from app.core.dependencies import SettingsDep
from app.session.connection import SessionConnection

router = APIRouter(tags=["session"])


@router.websocket("/session")
async def session(websocket: WebSocket, settings: SettingsDep) -> None:
    """Send ``{"type": "scene", "revision", "scene", "settings"?}``; get solve, batches, done."""
    await SessionConnection(websocket, settings).serve()
