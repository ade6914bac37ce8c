"""The one error body every 4xx/5xx answer of the API uses."""

from pydantic import BaseModel, Field


class ErrorDetail(BaseModel):
    """What went wrong and where.

    ``path`` is a JSON pointer into the request body (``"/scene/particles/0/sigma"``),
    ``""`` when the error is about the request as a whole.
    """

    path: str = Field(examples=["/scene/particles/0/sigma"])
    message: str = Field(examples=["sigma must be > 0, got -1"])


class ErrorPublic(BaseModel):
    """Body of an error response."""

    detail: ErrorDetail
