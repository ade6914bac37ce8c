"""kill -9 durability of the preset store under saves, versions, renames and deletes with tokens.

Runs the harness of ``backend/tests/app/test_presets_durability.py`` (:func:`kill_rounds`) for
more rounds than the test does: the real server (``python -m app``) on one SQLite file, four
clients writing with their presets' edit tokens (new presets, versions of a shared preset,
renames and deletes of their own), SIGKILL in the middle of each burst, a restart, and a check
of every write acknowledged so far. Prints one markdown row per round and the file's integrity.

Usage::

    .venv/bin/python bench/security_ownership.py [--rounds 5] [--acks 200]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))

from tests.app.test_presets_durability import (  # noqa: E402
    ACKS_BEFORE_KILL,
    CLIENTS,
    integrity,
    kill_rounds,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="kills in a row (default 5)")
    parser.add_argument(
        "--acks",
        type=int,
        default=200,
        help=f"acknowledged writes of a round before its kill (default 200; the test: "
        f"{ACKS_BEFORE_KILL})",
    )
    args = parser.parse_args()
    load = os.getloadavg()

    with tempfile.TemporaryDirectory(prefix="jetfield-kill9-") as folder:
        dist = Path(folder) / "dist"
        dist.mkdir()
        (dist / "index.html").write_text("<!doctype html><title>bench</title>")
        database = Path(folder) / "kill9.sqlite3"
        started = time.monotonic()
        results = kill_rounds(database, dist, args.rounds, args.acks)
        elapsed = time.monotonic() - started
        checks = integrity(database)

    print(f"# kill -9 during writes with edit tokens ({datetime.date.today().isoformat()})")
    print()
    print(f"- machine: {platform.machine()}, {os.cpu_count()} CPUs, {platform.platform()}")
    print(f"- load average before: {' '.join(f'{x:.2f}' for x in load)}")
    print(f"- command: {' '.join(sys.argv)}")
    print(
        f"- {CLIENTS} clients; each kill after >= {args.acks} acknowledged writes "
        "in the round (renames and deletes included); one SQLite file for every round"
    )
    print(f"- wall time {elapsed:.0f} s")
    print()
    print(
        "| round | saves | versions | renames | deletes | acknowledged | in flight at the kill "
        "| lost after restart |"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for number, r in enumerate(results, start=1):
        print(
            f"| {number} | {r.creates} | {r.versions} | {r.renames} | {r.deletes} "
            f"| {r.acknowledged} | {r.interrupted} | {len(r.problems)} |"
        )
    total = sum(r.acknowledged for r in results)
    lost = sum(len(r.problems) for r in results)
    print()
    print(f"Total: {len(results)} kills, {total} acknowledged writes, {lost} lost.")
    print(f"integrity_check: {checks[0]}, foreign_key_check: {checks[1] or 'no violation'}")
    for number, r in enumerate(results, start=1):
        for problem in r.problems:
            print(f"- round {number}: {problem}")


if __name__ == "__main__":
    main()
