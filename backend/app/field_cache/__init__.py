"""The temporary cache of imported fields, kept between their preview and their projection."""

from app.field_cache.cache import (
    CachedField,
    FieldCache,
    FieldHasNoVelocity,
    FieldNotFound,
    FieldTooLarge,
)

__all__ = [
    "CachedField",
    "FieldCache",
    "FieldHasNoVelocity",
    "FieldNotFound",
    "FieldTooLarge",
]
