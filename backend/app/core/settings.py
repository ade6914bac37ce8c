"""Server settings, read from the environment when first asked for (never at import)."""

from functools import lru_cache
from pathlib import Path

from pydantic import AliasChoices, Field
from pydantic_settings import BaseSettings, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parents[3]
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
    max_particles: int = Field(
        default=2000,
        ge=1,
        description=(
            "Most constrained (solved) particles a scene may hold, generated ones included."
        ),
    )
    max_free_particles: int = Field(
        default=50_000,
        ge=1,
        description="Most particles a scene may hold in all (free ones cost only evaluation).",
    )
    max_lines: int = Field(default=1000, ge=1)
    max_steps: int = Field(
        default=4000, ge=1, description="Most integration steps per line direction."
    )
    max_message_bytes: int = Field(
        default=2_000_000,
        ge=1024,
        description="Largest session message a client may send (UTF-8 bytes).",
    )
    coarse_lines: int = Field(
        default=12, ge=0, description="Lines of a session's coarse first pass."
    )
    session_batch_size: int = Field(
        default=64, ge=1, description="Seeds per streamline batch (3D)."
    )
    database_url: str | None = Field(
        default=None,
        validation_alias=AliasChoices("DATABASE_URL", "JETFIELD_DATABASE_URL", "database_url"),
        description=(
            "SQLAlchemy URL of the preset store; default SQLite at data/jetfield.sqlite3 "
            "in the checkout."
        ),
    )
    examples_dir: Path = REPO_ROOT / "examples"
    max_preset_bytes: int = Field(
        default=16_000_000,
        ge=1024,
        description=(
            "Largest preset scene (compact JSON bytes; a fitted field is ~100 bytes a particle)."
        ),
    )
    max_name_length: int = Field(default=120, ge=1, description="Longest preset name (characters).")
    max_description_length: int = Field(
        default=4000, ge=0, description="Longest preset description (characters)."
    )
    max_thumbnail_bytes: int = Field(
        default=256_000, ge=1024, description="Largest preset thumbnail (PNG bytes)."
    )
    log_level: str = "info"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """Return the process-wide settings, reading the environment on the first call."""
    return Settings()
