"""Errors shared across jetsolve.

A :class:`SceneError` locates a problem in a scene document with a JSON pointer
(RFC 6901), so the CLI, the API and the editor can all show where it is.
:class:`Cancelled` ends any long computation whose ``should_stop`` callback said so.
"""

from __future__ import annotations

__all__ = ["Cancelled", "SceneError", "json_pointer"]


def json_pointer(parts) -> str:
    """JSON pointer (RFC 6901) of a sequence of keys and indices.

    Parameters
    ----------
    parts : iterable of str or int
        Object keys and array indices from the document root.

    Returns
    -------
    str
        ``""`` for the root, otherwise ``"/a/0/b"`` with ``~`` and ``/`` escaped
        as ``~0`` and ``~1``.
    """
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in parts)


class SceneError(ValueError):
    """A scene document (or file) is invalid.

    Parameters
    ----------
    path : str
        JSON pointer of the offending value, e.g. ``"/particles/3/sigma"``;
        ``""`` means the document (or file) as a whole.
    message : str
        What is wrong, naming the offending value.

    Notes
    -----
    ``str(error)`` is ``"<path>: <message>"``, or just the message when the path is
    the document itself (``""``), e.g. ``"/particles/3/sigma: -1 is not greater than 0"``.
    """

    def __init__(self, path: str, message: str):
        if not isinstance(path, str) or (path and not path.startswith("/")):
            raise ValueError(f"path must be a JSON pointer string ('' or '/...'), got {path!r}")
        self.path = path
        self.message = str(message)
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message

    def __repr__(self) -> str:
        return f"SceneError(path={self.path!r}, message={self.message!r})"

    def __reduce__(self):
        # Keep the error picklable (it crosses process-pool boundaries).
        return (type(self), (self.path, self.message))


class Cancelled(Exception):
    """Raised when a ``should_stop`` callback asked a long job to stop."""
