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
    )


if __name__ == "__main__":
    main()
