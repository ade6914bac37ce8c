"""The preset repository on SQLite and (when installed) a real PostgreSQL server."""

import json
import re
import sqlite3
import threading
from collections import Counter
from pathlib import Path

import pytest
from sqlalchemy import inspect, text

from app.store import (
    PresetNotFound,
    PresetRepository,
    VersionNotFound,
    make_engine,
    new_preset_id,
    open_store,
)
from app.store import (
    database_url as resolve_url,
)
from app.store.db import DEFAULT_DATABASE_PATH, SQLITE_PRAGMAS
from app.store.migrate import current_revision, head_revision, upgrade_schema

from .presets_helpers import database_url, make_scene, postgres_admin_url  # noqa: F401 (fixtures)

SCENE = json.dumps(make_scene())


@pytest.fixture
def store(database_url: str):  # noqa: F811
    repo = open_store(database_url)
    yield repo
    repo.dispose()


def test_schema_is_created_at_the_head_revision(store: PresetRepository) -> None:
    assert current_revision(store.engine) == head_revision()
    names = set(inspect(store.engine).get_table_names())
    assert {"presets", "preset_tags", "preset_versions", "alembic_version"} <= names


def test_upgrading_twice_is_a_no_op(database_url: str) -> None:  # noqa: F811
    first = open_store(database_url)
    first.create("kept", SCENE, 1)
    first.dispose()
    second = open_store(database_url)
    assert [p.name for p in second.search().items] == ["kept"]
    assert current_revision(second.engine) == head_revision()
    second.dispose()


def test_create_then_get_returns_the_saved_fields(store: PresetRepository) -> None:
    preset = store.create(
        "<script>alert(1)</script>",
        SCENE,
        1,
        description="  as is \n",
        author="Ada",
        tags=["b", "a", "b"],
    )
    assert preset.name == "<script>alert(1)</script>"
    assert preset.description == "  as is \n"
    assert preset.tags == ("a", "b")
    assert preset.current_version == 1
    assert preset.created_at == preset.updated_at
    assert preset.created_at.utcoffset().total_seconds() == 0
    again, version = store.get_version(preset.id)
    assert again == preset
    assert version.version == 1 and json.loads(version.scene_json) == make_scene()


def test_share_ids_are_url_safe_and_carry_at_least_128_random_bits() -> None:
    ids = [new_preset_id() for _ in range(2000)]
    assert len(set(ids)) == len(ids)
    assert all(re.fullmatch(r"[A-Za-z0-9_-]+", i) for i in ids)
    # 6 bits per base64url character
    assert min(len(i) for i in ids) * 6 >= 128


def test_versions_are_kept_and_each_can_be_opened(store: PresetRepository) -> None:
    preset = store.create("p", json.dumps(make_scene(1.0)), 1, thumbnail=b"\x89PNG one")
    for tag in (2.0, 3.0):
        store.add_version(preset.id, json.dumps(make_scene(tag)), 1)
    assert store.get(preset.id).current_version == 3
    for n, tag in ((1, 1.0), (2, 2.0), (3, 3.0)):
        _, version = store.get_version(preset.id, n)
        assert json.loads(version.scene_json)["particles"][0]["momentum"][0] == tag
    summaries = store.list_versions(preset.id)
    assert [v.version for v in summaries] == [1, 2, 3]
    assert [v.has_thumbnail for v in summaries] == [True, False, False]
    assert store.get(preset.id).has_thumbnail is False
    with pytest.raises(VersionNotFound, match="has no version 4"):
        store.get_version(preset.id, 4)


def test_search_by_name_and_tag_sorts_and_pages(store: PresetRepository) -> None:
    made = [
        store.create(name, SCENE, 1, tags=tags)
        for name, tags in [
            ("Tornado A", ["3d"]),
            ("tornado b", ["3d", "wind"]),
            ("Ring 100%", ["3d"]),
            ("Shear", ["2d"]),
        ]
    ]
    newest_first = [p.id for p in reversed(made)]
    assert [p.id for p in store.search().items] == newest_first
    assert [p.id for p in store.search(descending=False).items] == newest_first[::-1]
    assert {p.name for p in store.search(query="TORNADO").items} == {"Tornado A", "tornado b"}
    assert [p.name for p in store.search(query="0%").items] == ["Ring 100%"]
    assert store.search(query="_").total == 0  # LIKE wildcards are literal
    assert [p.name for p in store.search(tag="wind").items] == ["tornado b"]
    by_name = store.search(query="tornado", tag="3d", sort="name", descending=False)
    assert [p.name for p in by_name.items] == ["Tornado A", "tornado b"]
    page = store.search(limit=3, offset=2)
    assert (page.total, [p.id for p in page.items]) == (4, newest_first[2:])
    with pytest.raises(ValueError, match="limit"):
        store.search(limit=0)
    with pytest.raises(ValueError, match="sort"):
        store.search(sort="size")  # type: ignore[arg-type]


def test_a_new_version_moves_the_preset_to_the_top(store: PresetRepository) -> None:
    old = store.create("old", SCENE, 1)
    store.create("new", SCENE, 1)
    store.add_version(old.id, SCENE, 1)
    assert [p.name for p in store.search().items] == ["old", "new"]
    assert [p.name for p in store.search(sort="created").items] == ["new", "old"]


def test_rename_changes_metadata_only(store: PresetRepository) -> None:
    preset = store.create("before", SCENE, 1, tags=["x"])
    renamed = store.update(preset.id, name="after", tags=["y", "z"])
    assert (renamed.name, renamed.tags, renamed.current_version) == ("after", ("y", "z"), 1)
    assert renamed.updated_at >= preset.updated_at
    assert store.search(query="before").total == 0 and store.search(query="after").total == 1
    assert store.update(preset.id, description="d").tags == ("y", "z")


def test_duplicate_copies_one_version_into_a_new_preset(store: PresetRepository) -> None:
    preset = store.create(
        "src", json.dumps(make_scene(1.0)), 1, author="Ada", tags=["t"], thumbnail=b"png"
    )
    store.add_version(preset.id, json.dumps(make_scene(2.0)), 1)
    copy = store.duplicate(preset.id, name="copy", version=1)
    assert copy.id != preset.id
    assert (copy.name, copy.author, copy.tags, copy.current_version, copy.has_thumbnail) == (
        "copy",
        "Ada",
        ("t",),
        1,
        True,
    )
    _, version = store.get_version(copy.id)
    assert json.loads(version.scene_json)["particles"][0]["momentum"][0] == 1.0
    with pytest.raises(VersionNotFound):
        store.duplicate(preset.id, name="x", version=9)


def test_delete_removes_versions_and_tags(store: PresetRepository) -> None:
    preset = store.create("gone", SCENE, 1, tags=["t"])
    store.add_version(preset.id, SCENE, 1)
    store.delete(preset.id)
    with pytest.raises(PresetNotFound):
        store.get(preset.id)
    with pytest.raises(PresetNotFound):
        store.delete(preset.id)
    with store.engine.connect() as conn:
        for table in ("preset_versions", "preset_tags"):
            assert conn.execute(text(f"SELECT count(*) FROM {table}")).scalar_one() == 0


def test_unknown_ids_raise_not_found(store: PresetRepository) -> None:
    for call in (
        lambda: store.get("nope"),
        lambda: store.add_version("nope", SCENE, 1),
        lambda: store.list_versions("nope"),
        lambda: store.update("nope", name="x"),
    ):
        with pytest.raises(PresetNotFound, match="nope"):
            call()


def test_a_failing_save_leaves_nothing_behind(
    store: PresetRepository, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(PresetRepository, "_insert_version", staticmethod(broken))
    with pytest.raises(RuntimeError, match="disk on fire"):
        store.create("half", SCENE, 1, tags=["t"])
    monkeypatch.undo()
    assert store.search().total == 0
    with store.engine.connect() as conn:
        assert conn.execute(text("SELECT count(*) FROM preset_tags")).scalar_one() == 0


def test_concurrent_versions_are_numbered_without_gaps_or_losses(store: PresetRepository) -> None:
    preset = store.create("shared", json.dumps(make_scene(0.0)), 1)
    threads_n, per_thread = 6, 8
    errors: list[BaseException] = []
    start = threading.Barrier(threads_n)

    def work(worker: int) -> None:
        try:
            start.wait()
            for k in range(per_thread):
                store.add_version(preset.id, json.dumps(make_scene(1000.0 * worker + k + 1)), 1)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(w,)) for w in range(threads_n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert errors == []
    total = 1 + threads_n * per_thread
    assert [v.version for v in store.list_versions(preset.id)] == list(range(1, total + 1))
    assert store.get(preset.id).current_version == total
    tags = Counter(
        json.loads(store.get_version(preset.id, n)[1].scene_json)["particles"][0]["momentum"][0]
        for n in range(2, total + 1)
    )
    expected = {1000.0 * w + k + 1 for w in range(threads_n) for k in range(per_thread)}
    assert set(tags) == expected and max(tags.values()) == 1


def test_concurrent_creates_all_land(store: PresetRepository) -> None:
    ids: list[str] = []
    lock = threading.Lock()

    def work(worker: int) -> None:
        for k in range(5):
            preset = store.create(f"w{worker}-{k}", SCENE, 1, tags=[f"w{worker}"])
            with lock:
                ids.append(preset.id)

    threads = [threading.Thread(target=work, args=(w,)) for w in range(5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert len(ids) == 25 and store.search(limit=100).total == 25
    assert all(store.search(tag=f"w{w}").total == 5 for w in range(5))


def test_sqlite_connections_get_wal_full_sync_and_foreign_keys(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'sub' / 'x.sqlite3'}")
    upgrade_schema(engine)
    with engine.connect() as conn:
        got = {
            name: str(conn.exec_driver_sql(f"PRAGMA {name}").scalar()).lower()
            for name, _ in SQLITE_PRAGMAS
        }
    # journal_mode answers a name, the others numbers: synchronous FULL = 2, foreign_keys ON = 1
    assert got == {
        "journal_mode": "wal",
        "synchronous": "2",
        "foreign_keys": "1",
        "busy_timeout": "30000",
    }
    engine.dispose()
    with sqlite3.connect(tmp_path / "sub" / "x.sqlite3") as raw:
        assert raw.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_settings_read_database_url_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    from app.core.settings import Settings

    monkeypatch.setenv("DATABASE_URL", "postgresql://team@db/jetfield")
    assert Settings().database_url == "postgresql://team@db/jetfield"
    monkeypatch.delenv("DATABASE_URL")
    assert Settings().database_url is None


def test_database_url_defaults_to_sqlite_under_data_and_adds_the_psycopg_driver() -> None:
    assert resolve_url(None) == f"sqlite:///{DEFAULT_DATABASE_PATH}"
    assert DEFAULT_DATABASE_PATH.parent.name == "data"
    assert resolve_url("postgresql://u:p@h:5/db") == "postgresql+psycopg://u:p@h:5/db"
    assert resolve_url("sqlite:////tmp/x.db") == "sqlite:////tmp/x.db"
    with pytest.raises(ValueError, match="database_url"):
        make_engine("mysql://u@h/db")


def test_migrations_match_the_table_definitions(database_url: str) -> None:  # noqa: F811
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    from app.store.tables import metadata

    engine = make_engine(resolve_url(database_url))
    upgrade_schema(engine)
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), metadata)
    engine.dispose()
    assert diff == []


def test_downgrade_to_base_and_upgrade_again(tmp_path: Path) -> None:
    from alembic import command

    from app.store.migrate import alembic_config

    engine = make_engine(f"sqlite:///{tmp_path / 'm.sqlite3'}")
    upgrade_schema(engine)
    config = alembic_config()
    with engine.begin() as conn:
        config.attributes["connection"] = conn
        command.downgrade(config, "base")
    assert set(inspect(engine).get_table_names()) == {"alembic_version"}
    upgrade_schema(engine)
    assert current_revision(engine) == head_revision()
    engine.dispose()
