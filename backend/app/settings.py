"""Server settings, read from the environment when first asked for (never at import)."""

from functools import lru_cache
from pathlib import Path

from pydantic import AliasChoices, Field
from pydantic_settings import BaseSettings, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The checkout holding ``backend/`` and ``frontend/`` (the package is installed editable)."""


class Settings(BaseSettings):
    """Everything the server can be told from outside.

    Every field reads ``JETFIELD_<NAME>``; ``port`` also reads plain ``PORT`` so that
    ``PORT=9000 npm start`` works.
    """

    model_config = SettingsConfigDict(env_prefix="JETFIELD_", frozen=True)

    host: str = "127.0.0.1"
    port: int = Field(
        default=8000,
        ge=1,
        le=65535,
        validation_alias=AliasChoices("PORT", "JETFIELD_PORT", "port"),
    )
    frontend_dist: Path = REPO_ROOT / "frontend" / "dist"
    max_particles: int = Field(default=2000, ge=1)
    max_lines: int = Field(default=1000, ge=1)
    log_level: str = "info"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """Return the process-wide settings, reading the environment on the first call."""
    return Settings()
