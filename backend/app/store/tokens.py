"""Edit tokens: made here, given to the preset's creator once, stored only as a hash.

A token is ``secrets.token_urlsafe(32)``: 256 random bits, 43 URL-safe characters. The store
keeps its SHA-256. A plain, fast hash is enough for a token this random: a slow, salted
password hash (bcrypt, argon2) defends guessable secrets against a dictionary, and there is
no dictionary for 256 random bits; what the hash buys is that a copy of the database (a
backup, a leaked file) gives nobody the right to edit. Comparisons use
:func:`hmac.compare_digest`, so the time they take says nothing about how much matched.
"""

import hashlib
import hmac
import re
import secrets

__all__ = [
    "EDIT_TOKEN_BYTES",
    "EDIT_TOKEN_PATTERN",
    "new_edit_token",
    "token_hash",
    "token_matches",
    "well_formed",
]

EDIT_TOKEN_BYTES = 32
"""Random bytes of an edit token: 256 bits, 43 URL-safe characters."""

EDIT_TOKEN_PATTERN = r"^[A-Za-z0-9_-]{16,128}$"
"""What a well-formed edit token looks like (anything else is refused before any lookup)."""

_WELL_FORMED = re.compile(EDIT_TOKEN_PATTERN)


def new_edit_token() -> str:
    """A new unguessable edit token (``secrets.token_urlsafe``, 256 random bits)."""
    return secrets.token_urlsafe(EDIT_TOKEN_BYTES)


def token_hash(token: str) -> str:
    """The SHA-256 of ``token`` in hex: what the store keeps."""
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def well_formed(token: str) -> bool:
    """Whether ``token`` has the shape of an edit token."""
    return _WELL_FORMED.fullmatch(token) is not None


def token_matches(token: str, stored_hash: str | None) -> bool:
    """Whether ``token`` is the one whose hash is ``stored_hash`` (never for a None hash)."""
    if stored_hash is None:
        return False
    return hmac.compare_digest(token_hash(token), stored_hash)
