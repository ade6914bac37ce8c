"""Helpers of the preset tests: scenes, a real PostgreSQL server, a free port."""

import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest


def make_scene(tag: float = 1.0) -> dict:
    """A valid 2D scene whose momentum x-component is ``tag`` (to tell saves apart)."""
    return {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "particles": [{"position": [0, 0], "sigma": 0.3, "order": 0, "momentum": [tag, 0]}],
        "elements": [],
    }


def free_port() -> int:
    """A TCP port nobody listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def postgres_bin() -> Path | None:
    """The folder with ``initdb`` and ``pg_ctl`` (Debian's layout first), or None."""
    candidates = sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True)
    found = shutil.which("initdb")
    if found:
        candidates.append(str(Path(found).resolve().parent))
    for folder in candidates:
        if (Path(folder) / "initdb").is_file() and (Path(folder) / "pg_ctl").is_file():
            return Path(folder)
    return None


def _as_postgres_user() -> list[str]:
    """Command prefix to run PostgreSQL tools: they refuse to run as root."""
    if os.geteuid() != 0:
        return []
    try:
        pwd.getpwnam("postgres")
    except KeyError:
        pytest.skip("PostgreSQL tools refuse to run as root and there is no 'postgres' user")
    if shutil.which("runuser") is None:
        pytest.skip("PostgreSQL tools refuse to run as root and runuser is missing")
    return ["runuser", "-u", "postgres", "--"]


def start_postgres() -> Iterator[str]:
    """Start a throw-away PostgreSQL server; yield its admin URL; stop and delete it after.

    Skips (not fails) when PostgreSQL or psycopg is not installed.
    """
    folder = postgres_bin()
    if folder is None:
        pytest.skip("PostgreSQL is not installed (no initdb/pg_ctl; Debian package 'postgresql')")
    try:
        import psycopg  # noqa: F401
    except ImportError:
        pytest.skip("psycopg is not installed (pip install -e '.[postgres]')")
    prefix = _as_postgres_user()
    root = Path(tempfile.mkdtemp(prefix="jetfield-pg-"))
    if prefix:
        shutil.chown(root, "postgres", "postgres")
    data, port = root / "data", free_port()
    run = lambda *args: subprocess.run(  # noqa: E731
        [*prefix, *map(str, args)], check=True, capture_output=True, text=True, timeout=60
    )
    try:
        run(
            folder / "initdb",
            "-D",
            data,
            "-U",
            "postgres",
            "--auth=trust",
            "-E",
            "UTF8",
            "--no-sync",
        )
        options = f"-p {port} -k {root} -c listen_addresses=127.0.0.1 -c fsync=off"
        run(
            folder / "pg_ctl",
            "-D",
            data,
            "-o",
            options,
            "-l",
            root / "server.log",
            "-w",
            "-t",
            "30",
            "start",
        )
    except subprocess.CalledProcessError as exc:
        shutil.rmtree(root, ignore_errors=True)
        pytest.fail(f"could not start PostgreSQL: {exc.stderr or exc.stdout}")
    try:
        yield f"postgresql://postgres@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run(
            [*prefix, str(folder / "pg_ctl"), "-D", str(data), "-m", "immediate", "stop"],
            capture_output=True,
            timeout=60,
        )
        shutil.rmtree(root, ignore_errors=True)


def fresh_postgres_database(admin_url: str) -> str:
    """Create an empty database on the server of ``admin_url``; return its URL."""
    import psycopg

    name = "jetfield_" + uuid.uuid4().hex[:12]
    with psycopg.connect(admin_url, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    return admin_url.rsplit("/", 1)[0] + "/" + name


@pytest.fixture(scope="session")
def postgres_admin_url() -> Iterator[str]:
    """Admin URL of a PostgreSQL server started for this test session (or a skip)."""
    yield from start_postgres()


@pytest.fixture(params=["sqlite", "postgresql"])
def database_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A new empty database: a SQLite file, then a PostgreSQL database (skipped if unavailable)."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'presets.sqlite3'}"
    return fresh_postgres_database(request.getfixturevalue("postgres_admin_url"))
