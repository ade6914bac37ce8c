"""Server settings, read from the environment when first asked for (never at import)."""

from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any

from pydantic import AliasChoices, Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parents[3]
"""The checkout holding ``backend/`` and ``frontend/`` (the package is installed editable)."""

#: Host names of this machine, always allowed in ``Host`` (``allowed_hosts`` adds to them).
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
#: Compact JSON of one particle at its longest: a 3D 1-jet (position, sigma, momentum, the 3 x 3
#: ``mu``) at full double precision is ~375 bytes.
PARTICLE_TEXT_BYTES = 400
#: What a session message holds besides its particles (settings, elements, meta).
MESSAGE_ENVELOPE_BYTES = 1024 * 1024


def session_message_limit(data: dict[str, Any]) -> int:
    """Default ``max_message_bytes``: room for a scene of ``max_free_particles`` particles.

    A scene the presets and exports accept within the particle limits must fit the session.
    """
    return data["max_free_particles"] * PARTICLE_TEXT_BYTES + MESSAGE_ENVELOPE_BYTES


def _names(value: Any) -> Any:
    """A comma-separated environment value as a tuple of names (other values as given)."""
    if isinstance(value, str):
        return tuple(part.strip() for part in value.split(",") if part.strip())
    return value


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
        default_factory=session_message_limit,
        ge=1024,
        description=(
            "Largest session message a client may send (UTF-8 bytes); default room for "
            "max_free_particles particles at their longest (400 bytes each) plus 1 MiB."
        ),
    )
    session_queue_bytes: int = Field(
        default=4 * 1024 * 1024,
        ge=1024,
        description=(
            "Most bytes of output a session keeps unsent (older revisions' output is dropped; "
            "a single larger message waits alone)."
        ),
    )
    session_send_timeout_s: float = Field(
        default=30.0,
        gt=0,
        description="A session whose client takes longer than this to take one message is closed.",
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
    sequence_root: Path = Field(
        default=REPO_ROOT / "data" / "sequences",
        description=(
            "The only folder whose frame sequences POST /api/sequence-projections reads and "
            "writes (its sub-folders included)."
        ),
    )
    sequence_scheduler: str | None = Field(
        default=None,
        description=(
            "Address of a Dask scheduler that computes sequence projections; default a local "
            "cluster started per job."
        ),
    )
    sequence_workers: int | None = Field(
        default=None, ge=1, description="Workers of that local cluster (default: one per core)."
    )
    projection_cores: int | None = Field(
        default=None,
        ge=1,
        description=(
            "Cores a projection job uses (a ratio fit's two order sweeps side by side, the final "
            "fit's products on threads); default: every core the server may run on."
        ),
    )
    log_level: str = "info"
    allowed_hosts: Annotated[tuple[str, ...], NoDecode] = Field(
        default=(),
        description=(
            "Host names the server answers besides the local ones (127.0.0.1, localhost, ::1) "
            "and ``host``; comma-separated in JETFIELD_ALLOWED_HOSTS, ``*`` for any."
        ),
    )
    allowed_origins: Annotated[tuple[str, ...], NoDecode] = Field(
        default=(),
        description=(
            "Origins (scheme://host[:port]) whose pages may open the session besides the "
            "server's own; comma-separated in JETFIELD_ALLOWED_ORIGINS."
        ),
    )

    _split_names = field_validator("allowed_hosts", "allowed_origins", mode="before")(_names)

    @property
    def trusted_hosts(self) -> tuple[str, ...]:
        """Every host name a request may name in ``Host``: the local ones, ``host``, the extra."""
        names = (*LOCAL_HOSTS, self.host, *self.allowed_hosts)
        return tuple(dict.fromkeys(name.lower() for name in names))


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """Return the process-wide settings, reading the environment on the first call."""
    return Settings()
