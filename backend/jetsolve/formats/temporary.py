"""Temporary files beside an output, made with the permissions an ordinary open would give.

``tempfile.mkstemp`` creates files readable by their owner only (0600); renamed over an output,
that mode stays, so an export would be unreadable to the rest of a team sharing a folder. These
files get 0666 less the umask, like ``open(path, "w")``.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

__all__ = ["make_temporary"]

_ATTEMPTS = 100


def make_temporary(directory, prefix: str = "", suffix: str = "") -> tuple[int, str]:
    """Create a new empty file ``directory/prefix<random>suffix``; ``(fd, path)`` like mkstemp.

    Raises
    ------
    FileExistsError
        When every name tried was taken (practically never).
    """
    folder = Path(directory)
    for _ in range(_ATTEMPTS):
        path = folder / f"{prefix}{secrets.token_hex(6)}{suffix}"
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o666)
        except FileExistsError:
            continue
        return fd, str(path)
    raise FileExistsError(f"no free temporary name in {str(folder)!r} after {_ATTEMPTS} tries")
