"""Imported fields kept for a while between the preview and the projection (``/api/fields``).

An upload is read once; its samples (cell-centred, see ``jetsolve.cell_grid_field``) are kept
on disk as ``.npy`` with a summary, and a frame's scalars (density, temperature, ...) beside
them as ``.npz``, so previewing other slices and projecting do not upload or
parse the file again. The cache is bounded: at most ``max_entries`` fields and ``max_bytes`` of
samples (the oldest go first), each kept ``ttl_seconds`` after its last use.
"""

from __future__ import annotations

import contextlib
import secrets
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from app.core.errors import Invalid, NotFound, TooLarge
from jetsolve import FieldSummary, Frame, GridField

DEFAULT_MAX_ENTRIES = 8
DEFAULT_MAX_BYTES = 1024 * 1024 * 1024
DEFAULT_TTL_SECONDS = 3600.0


class FieldNotFound(NotFound):
    """No cached field with that id (never existed, expired or evicted)."""

    def __init__(self, field_id: str, why: str) -> None:
        super().__init__(f"no field {field_id!r} ({why})", path="/id")
        self.field_id = field_id


class FieldTooLarge(TooLarge):
    """One field alone is bigger than the whole cache."""


class FieldHasNoVelocity(Invalid):
    """The field is a frame of scalars alone: there is no velocity to fit or slice."""

    def __init__(self, field_id: str) -> None:
        super().__init__(
            f"field {field_id!r} holds no velocity (a frame of scalars alone): it can be "
            "deformed, not projected",
            path="/field",
        )


@dataclass(frozen=True)
class CachedField:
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
    has_velocity: bool = True
    scalars: tuple = ()  # ((name, min, max), ...) of a frame's scalars
    scalars_path: Path | None = None

    def load(self) -> GridField:
        """The velocity samples, read back (a GridField checks them again);
        :class:`FieldHasNoVelocity` for a frame of scalars alone."""
        if not self.has_velocity:
            raise FieldHasNoVelocity(self.id)
        return GridField(np.load(self.path, allow_pickle=False), self.bounds_min, self.bounds_max)

    def load_preview(self) -> GridField:
        """The velocity samples, or zeros on the scalars' grid for a frame of scalars alone."""
        if self.has_velocity:
            return self.load()
        shape = tuple(self.summary.resolution)
        return GridField(np.zeros((*shape, len(shape))), self.bounds_min, self.bounds_max)

    def load_frame(self, with_velocity: bool = True) -> Frame:
        """The velocity (None for a frame of scalars alone, or when not ``with_velocity``) and
        the scalars, as a frame."""
        keep = self.has_velocity and (with_velocity or not self.scalars)
        velocity = np.load(self.path, allow_pickle=False) if keep else None
        scalars = {}
        if self.scalars_path is not None:
            with np.load(self.scalars_path, allow_pickle=False) as kept:
                scalars = {name: kept[f"arr_{k}"] for k, (name, _, _) in enumerate(self.scalars)}
        return Frame(self.bounds_min, self.bounds_max, velocity, scalars)


class FieldCache:
    """Fields by id in ``root``, bounded by count and bytes, expiring ``ttl_seconds`` after use."""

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
        self._entries: OrderedDict[str, CachedField] = OrderedDict()

    def put(
        self,
        data: GridField,
        summary: FieldSummary,
        format: str,
        name: str = "",
        *,
        scalars: dict | None = None,
        has_velocity: bool = True,
    ) -> CachedField:
        """Keep ``data`` (its velocity unless ``has_velocity`` is False) and a frame's
        ``scalars`` (name -> array on the same grid); older fields are dropped to make room.

        Raises
        ------
        FieldTooLarge
            When the field alone is bigger than ``max_bytes``.
        """
        scalars = dict(scalars or {})
        nbytes = int(data.velocity.nbytes) if has_velocity else 0
        nbytes += sum(int(np.asarray(v).nbytes) for v in scalars.values())
        if nbytes > self.max_bytes:
            raise FieldTooLarge(
                f"the field's samples take {nbytes:,} bytes; "
                f"the store keeps at most {self.max_bytes:,}"
            )
        field_id = secrets.token_urlsafe(12)
        path = self.root / f"{field_id}.npy"
        if has_velocity:
            np.save(path, data.velocity, allow_pickle=False)
        scalars_path = self.root / f"{field_id}-scalars.npz" if scalars else None
        if scalars_path is not None:
            np.savez(scalars_path, *scalars.values())  # by position: names may be any text
        ranges = tuple((k, float(np.min(v)), float(np.max(v))) for k, v in scalars.items())
        with self._lock:
            self._expire()
            while self._entries and (
                len(self._entries) >= self.max_entries or self._used() + nbytes > self.max_bytes
            ):
                self._drop(next(iter(self._entries)))
            entry = CachedField(
                field_id,
                format,
                name,
                path,
                tuple(map(float, data.grid.bounds_min)),
                tuple(map(float, data.grid.bounds_max)),
                summary,
                nbytes,
                self._clock() + self.ttl_seconds,
                has_velocity,
                ranges,
                scalars_path,
            )
            self._entries[field_id] = entry
        return entry

    def get(self, field_id: str) -> CachedField:
        """The field (its expiry pushed back); FieldNotFound when unknown or expired."""
        with self._lock:
            self._expire()
            entry = self._entries.get(field_id)
            if entry is None:
                raise FieldNotFound(field_id, "unknown, or expired: import it again")
            entry = replace(entry, expires_at=self._clock() + self.ttl_seconds)
            self._entries[field_id] = entry
            self._entries.move_to_end(field_id)
            return entry

    def delete(self, field_id: str) -> None:
        """Forget the field and delete its samples; FieldNotFound when unknown or expired."""
        with self._lock:
            if field_id not in self._entries:
                raise FieldNotFound(field_id, "unknown, or expired")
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
        with contextlib.suppress(OSError):
            self.root.rmdir()  # only when empty: the folder may be the user's

    def _used(self) -> int:
        return sum(e.nbytes for e in self._entries.values())

    def _expire(self) -> None:
        now = self._clock()
        for field_id in [k for k, e in self._entries.items() if e.expires_at <= now]:
            self._drop(field_id)

    def _drop(self, field_id: str) -> None:
        entry = self._entries.pop(field_id)
        entry.path.unlink(missing_ok=True)
        if entry.scalars_path is not None:
            entry.scalars_path.unlink(missing_ok=True)
