"""Imported fields kept for a while between the preview and the projection (``/api/fields``).

An upload is read once; its samples (cell-centred, see
:func:`jetsolve.fit.field_summary.cell_grid_field`) are kept on disk as ``.npy``
with a summary, so previewing other slices and projecting do not upload or
parse the file again.  The store is bounded: at most ``max_entries`` fields
and ``max_bytes`` of samples (the oldest go first), each kept ``ttl_seconds``
after its last use.
"""

from __future__ import annotations

import atexit
import os
import secrets
import tempfile
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Annotated

import numpy as np
from fastapi import Depends

from jetsolve.field.grid_field import GridField
from jetsolve.fit.field_summary import FieldSummary

ROOT_ENV = "JETFIELD_FIELDS_DIR"
MAX_BYTES_ENV = "JETFIELD_FIELDS_MAX_BYTES"
TTL_ENV = "JETFIELD_FIELDS_TTL_SECONDS"
DEFAULT_MAX_ENTRIES = 8
DEFAULT_MAX_BYTES = 1024 * 1024 * 1024
DEFAULT_TTL_SECONDS = 3600.0


class FieldNotFound(KeyError):
    """No stored field with that id (never existed, expired or evicted)."""


class FieldTooLarge(ValueError):
    """One field alone is bigger than the whole store."""


@dataclass(frozen=True)
class StoredField:
    """What is kept of an import: where its samples are, its box and summary."""

    id: str
    format: str
    name: str
    path: Path
    bounds_min: tuple
    bounds_max: tuple
    summary: FieldSummary
    nbytes: int
    expires_at: float

    def load(self) -> GridField:
        """The samples, read back (a GridField checks them again)."""
        return GridField(np.load(self.path, allow_pickle=False), self.bounds_min, self.bounds_max)


class FieldStore:
    """Fields by id in ``root``, bounded by count and bytes, expiring ``ttl_seconds`` after last use."""

    def __init__(
        self,
        root: Path,
        *,
        max_entries: int = DEFAULT_MAX_ENTRIES,
        max_bytes: int = DEFAULT_MAX_BYTES,
        ttl_seconds: float = DEFAULT_TTL_SECONDS,
        clock: Callable[[], float] = time.time,
    ):
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries}")
        if max_bytes < 1:
            raise ValueError(f"max_bytes must be >= 1, got {max_bytes}")
        if not ttl_seconds > 0:
            raise ValueError(f"ttl_seconds must be > 0, got {ttl_seconds}")
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.max_entries, self.max_bytes, self.ttl_seconds = (
            max_entries,
            max_bytes,
            float(ttl_seconds),
        )
        self._clock = clock
        self._lock = threading.Lock()
        self._entries: OrderedDict[str, StoredField] = OrderedDict()

    def put(
        self, data: GridField, summary: FieldSummary, format: str, name: str = ""
    ) -> StoredField:
        """Keep ``data``; older fields are dropped to make room. FieldTooLarge when it can never fit."""
        nbytes = int(data.velocity.nbytes)
        if nbytes > self.max_bytes:
            raise FieldTooLarge(
                f"the field's samples take {nbytes:,} bytes; the store keeps at most {self.max_bytes:,}"
            )
        field_id = secrets.token_urlsafe(12)
        path = self.root / f"{field_id}.npy"
        np.save(path, data.velocity, allow_pickle=False)
        with self._lock:
            self._expire()
            while self._entries and (
                len(self._entries) >= self.max_entries or self._used() + nbytes > self.max_bytes
            ):
                self._drop(next(iter(self._entries)))
            entry = StoredField(
                field_id,
                format,
                name,
                path,
                tuple(map(float, data.grid.bounds_min)),
                tuple(map(float, data.grid.bounds_max)),
                summary,
                nbytes,
                self._clock() + self.ttl_seconds,
            )
            self._entries[field_id] = entry
        return entry

    def get(self, field_id: str) -> StoredField:
        """The field (its expiry pushed back); FieldNotFound when unknown or expired."""
        with self._lock:
            self._expire()
            entry = self._entries.get(field_id)
            if entry is None:
                raise FieldNotFound(field_id)
            entry = replace(entry, expires_at=self._clock() + self.ttl_seconds)
            self._entries[field_id] = entry
            self._entries.move_to_end(field_id)
            return entry

    def delete(self, field_id: str) -> None:
        with self._lock:
            if field_id not in self._entries:
                raise FieldNotFound(field_id)
            self._drop(field_id)

    def __len__(self) -> int:
        with self._lock:
            self._expire()
            return len(self._entries)

    def shutdown(self) -> None:
        """Forget every field and delete the folder (when it is then empty)."""
        with self._lock:
            for field_id in list(self._entries):
                self._drop(field_id)
        try:
            self.root.rmdir()  # only when empty: the folder may be the user's
        except OSError:
            pass

    def _used(self) -> int:
        return sum(e.nbytes for e in self._entries.values())

    def _expire(self) -> None:
        now = self._clock()
        for field_id in [k for k, e in self._entries.items() if e.expires_at <= now]:
            self._drop(field_id)

    def _drop(self, field_id: str) -> None:
        entry = self._entries.pop(field_id)
        entry.path.unlink(missing_ok=True)


@lru_cache(maxsize=1)
def get_field_store() -> FieldStore:
    """Created on first use under ``$JETFIELD_FIELDS_DIR`` or a per-process temp folder (removed at exit)."""
    root = os.environ.get(ROOT_ENV) or str(
        Path(tempfile.gettempdir()) / f"jetfield-fields-{os.getpid()}"
    )
    store = FieldStore(
        Path(root),
        max_bytes=int(os.environ.get(MAX_BYTES_ENV) or DEFAULT_MAX_BYTES),
        ttl_seconds=float(os.environ.get(TTL_ENV) or DEFAULT_TTL_SECONDS),
    )
    atexit.register(store.shutdown)
    return store


FieldStoreDep = Annotated[FieldStore, Depends(get_field_store)]
