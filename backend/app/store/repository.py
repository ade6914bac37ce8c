"""Reading and writing presets: every public method is one transaction.

A write either commits whole or not at all (one ``BEGIN ... COMMIT`` around the
preset row, its tags and its version).  Concurrent ``add_version`` calls on one
preset are serialized: SQLite by the write lock that ``BEGIN IMMEDIATE`` takes,
PostgreSQL by ``SELECT ... FOR UPDATE`` on the preset row; the primary key
``(preset_id, version)`` makes a duplicate version number impossible either way.

Each preset's edit token is kept as a hash (:mod:`app.store.tokens`), read only by
:meth:`PresetRepository.owner_token_hash` and :meth:`PresetRepository.owned`; whether a
request may write is the caller's decision, not the store's.
"""

import secrets
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime
from typing import Literal

from sqlalchemy import Connection, Engine, delete, func, insert, select, update

from app.store.db import WRITE_OPTION, database_url, make_engine
from app.store.migrate import upgrade_schema
from app.store.records import (
    PresetNotFound,
    PresetPage,
    PresetRecord,
    VersionNotFound,
    VersionRecord,
    VersionSummary,
)
from app.store.tables import preset_tags, preset_versions, presets
from app.store.tokens import token_matches

SHARE_ID_BYTES = 18
"""Random bytes of a share id: 144 bits, 24 URL-safe characters."""

SortKey = Literal["updated", "created", "name"]
SORT_COLUMNS = {
    "updated": presets.c.updated_at,
    "created": presets.c.created_at,
    "name": presets.c.name_folded,
}


_CURRENT_HAS_THUMBNAIL = (
    select(preset_versions.c.thumbnail.is_not(None))
    .where(
        preset_versions.c.preset_id == presets.c.id,
        preset_versions.c.version == presets.c.current_version,
    )
    .scalar_subquery()
    .label("has_thumbnail")
)


def _presets_query():
    return select(presets, _CURRENT_HAS_THUMBNAIL)


def new_preset_id() -> str:
    """An unguessable, URL-safe share id (``secrets.token_urlsafe``, 144 random bits)."""
    return secrets.token_urlsafe(SHARE_ID_BYTES)


def _now() -> datetime:
    return datetime.now(UTC)


def _tags(values: Iterable[str]) -> tuple[str, ...]:
    """Sorted, de-duplicated tags."""
    return tuple(sorted(set(values)))


class PresetRepository:
    """Presets and their versions in one database.

    Parameters
    ----------
    engine : sqlalchemy.Engine
        From :func:`app.store.make_engine`; the schema must be at head
        (:func:`app.store.upgrade_schema`).
    """

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    # ----------------------------------------------------------------- transactions

    @contextmanager
    def _write(self) -> Iterator[Connection]:
        with self.engine.connect() as connection:
            connection.execution_options(**{WRITE_OPTION: True})
            with connection.begin():
                yield connection

    @contextmanager
    def _read(self) -> Iterator[Connection]:
        with self.engine.connect() as connection, connection.begin():
            yield connection

    # ----------------------------------------------------------------- helpers

    @staticmethod
    def _preset(connection: Connection, preset_id: str, *, lock: bool = False) -> PresetRecord:
        query = _presets_query().where(presets.c.id == preset_id)
        if lock:
            query = select(presets.c.id).where(presets.c.id == preset_id).with_for_update()
            if connection.execute(query).first() is None:
                raise PresetNotFound(preset_id)
            query = _presets_query().where(presets.c.id == preset_id)
        row = connection.execute(query).mappings().first()
        if row is None:
            raise PresetNotFound(preset_id)
        tags = connection.execute(
            select(preset_tags.c.tag)
            .where(preset_tags.c.preset_id == preset_id)
            .order_by(preset_tags.c.tag)
        ).scalars()
        return _record(row, tuple(tags))

    @staticmethod
    def _insert_version(
        connection: Connection,
        preset_id: str,
        version: int,
        scene_json: str,
        schema_version: int,
        thumbnail: bytes | None,
        now: datetime,
    ) -> VersionSummary:
        connection.execute(
            insert(preset_versions).values(
                preset_id=preset_id,
                version=version,
                schema_version=schema_version,
                scene=scene_json,
                thumbnail=thumbnail,
                created_at=now,
            )
        )
        return VersionSummary(preset_id, version, schema_version, thumbnail is not None, now)

    @staticmethod
    def _insert_preset(
        connection: Connection,
        name: str,
        description: str,
        author: str,
        tags: Sequence[str],
        now: datetime,
        edit_token_hash: str | None,
        published: bool,
    ) -> str:
        preset_id = new_preset_id()
        connection.execute(
            insert(presets).values(
                id=preset_id,
                name=name,
                name_folded=name.casefold(),
                description=description,
                author=author,
                created_at=now,
                updated_at=now,
                current_version=1,
                edit_token_hash=edit_token_hash,
                published=published,
            )
        )
        if tags:
            connection.execute(
                insert(preset_tags), [{"preset_id": preset_id, "tag": t} for t in tags]
            )
        return preset_id

    # ----------------------------------------------------------------- writes

    def create(
        self,
        name: str,
        scene_json: str,
        schema_version: int,
        *,
        description: str = "",
        author: str = "",
        tags: Iterable[str] = (),
        thumbnail: bytes | None = None,
        edit_token_hash: str | None = None,
        published: bool = False,
    ) -> PresetRecord:
        """Save a new preset with its first version (number 1).

        Parameters
        ----------
        name, description, author : str
            Stored verbatim.
        scene_json : str
            The scene document as JSON text (validated by the caller).
        schema_version : int
            The document's ``schemaVersion``.
        tags : iterable of str
            Stored de-duplicated and sorted.
        thumbnail : bytes, optional
            PNG bytes.
        edit_token_hash : str, optional
            :func:`app.store.tokens.token_hash` of the preset's edit token; None: no owner.
        published : bool
            Listed in the team library.
        """
        now = _now()
        with self._write() as connection:
            preset_id = self._insert_preset(
                connection,
                name,
                description,
                author,
                _tags(tags),
                now,
                edit_token_hash,
                published,
            )
            self._insert_version(
                connection, preset_id, 1, scene_json, schema_version, thumbnail, now
            )
            return self._preset(connection, preset_id)

    def add_version(
        self,
        preset_id: str,
        scene_json: str,
        schema_version: int,
        *,
        thumbnail: bytes | None = None,
    ) -> VersionSummary:
        """Save a new version of a preset; it becomes the current one.

        Raises
        ------
        PresetNotFound
        """
        now = _now()
        with self._write() as connection:
            current = self._preset(connection, preset_id, lock=True).current_version
            summary = self._insert_version(
                connection, preset_id, current + 1, scene_json, schema_version, thumbnail, now
            )
            connection.execute(
                update(presets)
                .where(presets.c.id == preset_id)
                .values(current_version=current + 1, updated_at=now)
            )
            return summary

    def update(
        self,
        preset_id: str,
        *,
        name: str | None = None,
        description: str | None = None,
        tags: Iterable[str] | None = None,
    ) -> PresetRecord:
        """Rename a preset or change its description or tags (None: keep).

        Raises
        ------
        PresetNotFound
        """
        values: dict[str, object] = {}
        if name is not None:
            values.update(name=name, name_folded=name.casefold())
        if description is not None:
            values["description"] = description
        with self._write() as connection:
            self._preset(connection, preset_id, lock=True)
            if tags is not None:
                connection.execute(delete(preset_tags).where(preset_tags.c.preset_id == preset_id))
                new_tags = _tags(tags)
                if new_tags:
                    connection.execute(
                        insert(preset_tags), [{"preset_id": preset_id, "tag": t} for t in new_tags]
                    )
            if values or tags is not None:
                values["updated_at"] = _now()
                connection.execute(
                    update(presets).where(presets.c.id == preset_id).values(**values)
                )
            return self._preset(connection, preset_id)

    def duplicate(
        self,
        preset_id: str,
        *,
        name: str,
        version: int | None = None,
        author: str | None = None,
        edit_token_hash: str | None = None,
    ) -> PresetRecord:
        """Copy one version of a preset (default: the latest) into a new preset as its version 1.

        The copy keeps description and tags, and the author unless ``author`` is given; it is
        not published and its owner is ``edit_token_hash`` (the source's owner is not copied).

        Raises
        ------
        PresetNotFound, VersionNotFound
        """
        now = _now()
        with self._write() as connection:
            source = self._preset(connection, preset_id)
            wanted = source.current_version if version is None else version
            row = self._version_row(connection, source, wanted)
            new_id = self._insert_preset(
                connection,
                name,
                source.description,
                source.author if author is None else author,
                source.tags,
                now,
                edit_token_hash,
                False,
            )
            self._insert_version(
                connection, new_id, 1, row.scene, row.schema_version, row.thumbnail, now
            )
            return self._preset(connection, new_id)

    def set_published(self, preset_id: str, published: bool) -> PresetRecord:
        """List the preset in the team library, or take it out (its dates are kept).

        Raises
        ------
        PresetNotFound
        """
        with self._write() as connection:
            self._preset(connection, preset_id, lock=True)
            connection.execute(
                update(presets).where(presets.c.id == preset_id).values(published=published)
            )
            return self._preset(connection, preset_id)

    def delete(self, preset_id: str) -> None:
        """Delete a preset with all its versions and tags.

        Raises
        ------
        PresetNotFound
        """
        with self._write() as connection:
            deleted = connection.execute(delete(presets).where(presets.c.id == preset_id)).rowcount
            if deleted == 0:
                raise PresetNotFound(preset_id)

    # ----------------------------------------------------------------- reads

    def get(self, preset_id: str) -> PresetRecord:
        """The preset's metadata.

        Raises
        ------
        PresetNotFound
        """
        with self._read() as connection:
            return self._preset(connection, preset_id)

    def owner_token_hash(self, preset_id: str) -> str | None:
        """The hash of the preset's edit token; None when it has no owner.

        Raises
        ------
        PresetNotFound
        """
        with self._read() as connection:
            found = connection.execute(
                select(presets.c.edit_token_hash).where(presets.c.id == preset_id)
            ).first()
        if found is None:
            raise PresetNotFound(preset_id)
        return found.edit_token_hash

    def owned(self, tokens: Mapping[str, str]) -> frozenset[str]:
        """The ids of ``tokens`` (id -> edit token) whose token is the preset's own.

        Ids of no preset, of a preset without owner and wrong tokens are left out alike.
        """
        if not tokens:
            return frozenset()
        with self._read() as connection:
            rows = connection.execute(
                select(presets.c.id, presets.c.edit_token_hash).where(
                    presets.c.id.in_(list(tokens))
                )
            ).all()
        return frozenset(r.id for r in rows if token_matches(tokens[r.id], r.edit_token_hash))

    @staticmethod
    def _version_row(connection: Connection, preset: PresetRecord, version: int):
        row = connection.execute(
            select(preset_versions).where(
                preset_versions.c.preset_id == preset.id, preset_versions.c.version == version
            )
        ).first()
        if row is None:
            raise VersionNotFound(preset.id, version, preset.current_version)
        return row

    def get_version(
        self, preset_id: str, version: int | None = None
    ) -> tuple[PresetRecord, VersionRecord]:
        """The preset and one of its versions (default: the latest), read in one snapshot.

        Raises
        ------
        PresetNotFound, VersionNotFound
        """
        with self._read() as connection:
            preset = self._preset(connection, preset_id)
            row = self._version_row(
                connection, preset, preset.current_version if version is None else version
            )
            return preset, VersionRecord(
                preset_id=row.preset_id,
                version=row.version,
                schema_version=row.schema_version,
                scene_json=row.scene,
                thumbnail=row.thumbnail,
                created_at=row.created_at,
            )

    def list_versions(self, preset_id: str) -> tuple[VersionSummary, ...]:
        """Every version of a preset, oldest first.

        Raises
        ------
        PresetNotFound
        """
        with self._read() as connection:
            self._preset(connection, preset_id)
            rows = connection.execute(
                select(
                    preset_versions.c.version,
                    preset_versions.c.schema_version,
                    preset_versions.c.thumbnail.is_not(None).label("has_thumbnail"),
                    preset_versions.c.created_at,
                )
                .where(preset_versions.c.preset_id == preset_id)
                .order_by(preset_versions.c.version)
            )
            return tuple(
                VersionSummary(
                    preset_id, r.version, r.schema_version, bool(r.has_thumbnail), r.created_at
                )
                for r in rows
            )

    def search(
        self,
        *,
        query: str | None = None,
        tag: str | None = None,
        sort: SortKey = "updated",
        descending: bool = True,
        limit: int = 20,
        offset: int = 0,
        published: bool | None = None,
        ids: Collection[str] | None = None,
    ) -> PresetPage:
        """One page of presets whose name contains ``query`` (any case) and that carry ``tag``.

        Parameters
        ----------
        query : str, optional
            Substring of the name, compared after ``casefold()``; ``%`` and ``_`` are literal.
        tag : str, optional
            Exact tag.
        published : bool, optional
            Only presets in the team library (True) or out of it (False); None: both.
        ids : collection of str, optional
            Only these presets; None: any.
        sort : {"updated", "created", "name"}
        descending : bool
        limit : int
            Page size, >= 1.
        offset : int
            Presets to skip, >= 0.

        Raises
        ------
        ValueError
            For a bad ``sort``, ``limit`` or ``offset``, naming it.
        """
        if sort not in SORT_COLUMNS:
            raise ValueError(f"sort must be one of {', '.join(SORT_COLUMNS)}, got {sort!r}")
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
            raise ValueError(f"limit must be an integer >= 1, got {limit!r}")
        if isinstance(offset, bool) or not isinstance(offset, int) or offset < 0:
            raise ValueError(f"offset must be an integer >= 0, got {offset!r}")
        conditions = []
        if query:
            conditions.append(presets.c.name_folded.contains(query.casefold(), autoescape=True))
        if tag is not None:
            conditions.append(
                presets.c.id.in_(select(preset_tags.c.preset_id).where(preset_tags.c.tag == tag))
            )
        if published is not None:
            conditions.append(presets.c.published == published)
        if ids is not None:
            conditions.append(presets.c.id.in_(list(ids)))
        column = SORT_COLUMNS[sort]
        order = (
            (column.desc(), presets.c.id.desc())
            if descending
            else (column.asc(), presets.c.id.asc())
        )
        with self._read() as connection:
            total = connection.execute(
                select(func.count()).select_from(presets).where(*conditions)
            ).scalar_one()
            rows = (
                connection.execute(
                    _presets_query().where(*conditions).order_by(*order).limit(limit).offset(offset)
                )
                .mappings()
                .all()
            )
            ids = [row["id"] for row in rows]
            tags: dict[str, list[str]] = {i: [] for i in ids}
            if ids:
                for preset_id, tag_value in connection.execute(
                    select(preset_tags.c.preset_id, preset_tags.c.tag)
                    .where(preset_tags.c.preset_id.in_(ids))
                    .order_by(preset_tags.c.tag)
                ):
                    tags[preset_id].append(tag_value)
            items = tuple(_record(row, tuple(tags[row["id"]])) for row in rows)
            return PresetPage(items=items, total=total, limit=limit, offset=offset)

    def dispose(self) -> None:
        """Close the engine's pooled connections."""
        self.engine.dispose()


def _record(row, tags: tuple[str, ...]) -> PresetRecord:
    return PresetRecord(
        id=row["id"],
        name=row["name"],
        description=row["description"],
        author=row["author"],
        tags=tags,
        created_at=row["created_at"],
        updated_at=row["updated_at"],
        current_version=row["current_version"],
        has_thumbnail=bool(row["has_thumbnail"]),
        published=bool(row["published"]),
        has_owner=row["edit_token_hash"] is not None,
    )


def open_store(configured_url: str | None) -> PresetRepository:
    """Open the store at ``configured_url`` (None: the default SQLite file), migrated to head."""
    engine = make_engine(database_url(configured_url))
    upgrade_schema(engine)
    return PresetRepository(engine)
