"""Bodies of ``/api/health``."""

from typing import Literal

from pydantic import BaseModel


class HealthPublic(BaseModel):
    """Liveness answer."""

    status: Literal["ok"]
