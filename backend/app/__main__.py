"""``python -m app``: serve the app on the configured host and port (``PORT`` overrides)."""

import uvicorn

from app.settings import get_settings


def main() -> None:
    """Run uvicorn with the app factory."""
    settings = get_settings()
    uvicorn.run(
        "app.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        # above the session's own limit, so that limit answers with a message, not a close
        ws_max_size=max(16 * 2**20, 2 * settings.max_message_bytes),
    )


if __name__ == "__main__":
    main()
