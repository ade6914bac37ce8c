"""Input hardening, measured: the API fuzzed against its OpenAPI document, and the probes of #24.

1. Fuzzing: runs ``backend/tests/app/test_fuzz_openapi.py`` (schemathesis inside pytest, the
   CI test) with ``--examples`` generated requests per operation and mode instead of CI's 25,
   counting every request the fuzzer sends, its status, and every answer a check refused
   (5xx, undeclared status or content type, body off its schema), by operation.
2. Probes: the hand-made requests of issue #24 (items 2, 4 and 6) against a fresh app, each
   with the status and body it got.

``--backend DIR`` runs another tree's ``app`` and ``jetsolve`` (e.g. a ``git archive`` of an
older commit) under the same test and probes, to compare before and after.

Run: ``.venv/bin/python bench/security_input.py [--examples 200] [--backend DIR] [--out FILE]``.
"""

from __future__ import annotations

import argparse
import collections
import datetime
import json
import logging
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FUZZ_TEST = REPO / "backend" / "tests" / "app" / "test_fuzz_openapi.py"
#: The host name schemathesis's ASGI client and Starlette's TestClient send.
TEST_HOST = "testserver"


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=200, help="per operation and mode")
    parser.add_argument("--backend", type=Path, default=REPO / "backend", help="app + jetsolve")
    parser.add_argument("--out", type=Path, default=None, help="also write the report here")
    return parser.parse_args()


# -- fuzzing -----------------------------------------------------------------


class Tally:
    """Requests, statuses and refused answers by operation, filled by schemathesis hooks."""

    def __init__(self) -> None:
        self.requests: collections.Counter[str] = collections.Counter()
        self.statuses: collections.Counter[int] = collections.Counter()
        self.server_errors: collections.Counter[str] = collections.Counter()
        self.refused: collections.Counter[tuple[str, str]] = collections.Counter()
        self.samples: dict[tuple[str, str], str] = {}

    def install(self) -> None:
        import schemathesis

        @schemathesis.hook
        def after_call(context, case, response) -> None:
            label = case.operation.label
            self.requests[label] += 1
            self.statuses[response.status_code] += 1
            if response.status_code >= 500:
                self.server_errors[label] += 1

        @schemathesis.hook
        def after_validate(context, case, response, results) -> None:
            for result in results:
                if result.failure is not None:
                    key = (case.operation.label, result.name)
                    self.refused[key] += 1
                    self.samples.setdefault(key, f"{response.status_code} {result.failure.title}")


def fuzz(examples: int) -> tuple[Tally, int, float]:
    """Run the CI fuzz test with ``examples``; the tally, pytest's exit code and the seconds."""
    import pytest

    os.environ["JETFIELD_FUZZ_EXAMPLES"] = str(examples)
    tally = Tally()
    tally.install()
    started = time.perf_counter()
    code = pytest.main(
        [str(FUZZ_TEST), "-q", "-p", "no:cacheprovider", "-p", "no:warnings", "--tb=line"]
    )
    return tally, int(code), time.perf_counter() - started


# -- probes ------------------------------------------------------------------


def _scene(**changes) -> dict:
    scene = {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "particles": [{"position": [0, 0], "sigma": 0.3, "order": 0, "momentum": [1, 0]}],
        "elements": [],
    }
    scene.update(changes)
    return scene


def _nested(levels: int, leaf: object = 1) -> object:
    value = leaf
    for _ in range(levels):
        value = {"a": value}
    return value


def _shown(text: str) -> str:
    """An error answer as ``path: message`` (the path cut short), anything else cut short."""
    try:
        answer = json.loads(text)
    except ValueError:
        return text[:100]
    detail = answer.get("detail", answer) if isinstance(answer, dict) else None
    if not (isinstance(detail, dict) and "message" in detail):
        return text[:100]
    path = detail.get("path", "")
    path = path if len(path) <= 40 else path[:37] + "..."
    kind = f"{answer['type']} " if "type" in answer else ""
    return f"{kind}{path!r}: {detail['message']}"[:200]


def _nested_text(levels: int) -> str:
    """``"meta": {"a": {"a": ... 1}}`` as text (json.dumps recurses once per level)."""
    return '"meta": ' + '{"a": ' * levels + "1" + "}" * levels


def probes() -> list[tuple[str, int, str]]:
    """(probe, status, body) of each hand-made request of #24, items 2, 4 and 6."""
    from fastapi.testclient import TestClient

    from app.core.settings import Settings
    from app.main import create_app

    big = 2**63
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(database_url=f"sqlite:///{tmp}/probes.sqlite3", frontend_dist=tmp)
        client = TestClient(create_app(settings), raise_server_exceptions=False)

        def probe(name: str, method: str, url: str, **kwargs) -> object:
            response = client.request(method, url, **kwargs)
            rows.append((name, response.status_code, _shown(response.text)))
            return response

        created = probe(
            "create a preset", "POST", "/api/presets", json={"name": "p", "scene": _scene()}
        )
        body = created.json() if created.status_code == 201 else {}
        preset = body.get("id", "missing")
        token = body.get("editToken")
        auth = {"Authorization": f"Bearer {token}"} if token else {}
        poison = {"scene": _scene(meta=_nested(300))}
        probe(
            "2: version with meta 300 deep",
            "POST",
            f"/api/presets/{preset}/versions",
            json=poison,
            headers=auth,
        )
        probe("2: read it after", "GET", f"/api/presets/{preset}")
        probe("4: offset 2^63", "GET", f"/api/presets?offset={big}")
        probe("4: version 2^63", "GET", f"/api/presets/{preset}/versions/{big}")
        probe(
            "4: thumbnail of version 2^63",
            "GET",
            f"/api/presets/{preset}/versions/{big}/thumbnail.png",
        )
        probe("4: share link ?v=2^63", "GET", f"/p/{preset}?v={big}")
        probe(
            "4: duplicate version 2^63",
            "POST",
            f"/api/presets/{preset}/duplicate",
            json={"version": big},
        )
        for route, extra in (("/api/streamlines", {}), ("/api/exports", {"format": "csv"})):
            probe(
                f"4: {route} meta 700 deep",
                "POST",
                route,
                json={"scene": _scene(meta=_nested(700)), **extra},
            )
            text = json.dumps({"scene": _scene(meta=_nested(700, float("nan"))), **extra})
            probe(
                f"4: {route} meta 700 deep, NaN at the bottom",
                "POST",
                route,
                content=text,
                headers={"content-type": "application/json"},
            )
        fast = _scene()
        fast["particles"][0]["momentum"] = [1e300, 0]
        probe("4: momentum 1e300", "POST", "/api/streamlines", json={"scene": fast})
        probe(
            "4: bounds [0, 1e-300]",
            "POST",
            "/api/streamlines",
            json={"scene": _scene(bounds={"min": [0, 0], "max": [1e-300, 1e-300]})},
        )
        probe(
            "4: bounds +-1e300",
            "POST",
            "/api/streamlines",
            json={"scene": _scene(bounds={"min": [-1e300, -1e300], "max": [1e300, 1e300]})},
        )
        for route in ("/api/streamlines", "/api/exports", "/api/presets"):
            probe(
                f"6: invalid UTF-8 to {route}",
                "POST",
                route,
                content=b'{"name": "\xff"}',
                headers={"content-type": "application/json"},
            )
        deep = b'{"scene": ' + b"[" * 3000 + b"]" * 3000 + b"}"
        probe(
            "4: body 3000 deep",
            "POST",
            "/api/streamlines",
            content=deep,
            headers={"content-type": "application/json"},
        )
        for levels in (600, 1100):
            scene = json.dumps(_scene(meta=0)).replace('"meta": 0', _nested_text(levels))
            name = f"4: session meta {levels} deep"
            try:
                with client.websocket_connect("/api/session") as ws:
                    ws.send_text(f'{{"type": "scene", "revision": {levels}, "scene": {scene}}}')
                    rows.append((name, 101, _shown(ws.receive_text())))
            except Exception as exc:  # the session ended instead of answering
                rows.append((name, 101, f"session ended without an answer ({type(exc).__name__})"))
    return rows


# -- report ------------------------------------------------------------------


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def report(args, commit: str, tally: Tally, code: int, seconds: float, rows) -> str:
    import schemathesis

    lines = [
        f"# security_input ({datetime.date.today().isoformat()})",
        "",
        f"- machine: {platform.platform()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, schemathesis {schemathesis.__version__}",
        f"- checkout at commit {commit} when the run started (working tree), backend "
        f"{args.backend}",
        f"- fuzzing: {FUZZ_TEST.relative_to(REPO)} with {args.examples} examples per operation "
        f"and mode (examples, fuzzing, coverage), derandomized; pytest exit code {code}, "
        f"{seconds:.0f} s",
        "",
        f"Requests: {sum(tally.requests.values())} to {len(tally.requests)} operations; "
        f"5xx: {sum(tally.server_errors.values())}; answers a check refused: "
        f"{sum(tally.refused.values())}.",
        "",
        "| operation | requests | 5xx |",
        "| --- | ---: | ---: |",
    ]
    for label, count in sorted(tally.requests.items()):
        lines.append(f"| {label} | {count} | {tally.server_errors[label]} |")
    lines += ["", "Statuses: " + ", ".join(f"{s}: {n}" for s, n in sorted(tally.statuses.items()))]
    if tally.refused:
        lines += [
            "",
            "| operation | check | answers refused | first |",
            "| --- | --- | ---: | --- |",
        ]
        for (label, check), count in sorted(tally.refused.items()):
            lines.append(f"| {label} | {check} | {count} | {tally.samples[(label, check)]} |")
    lines += ["", "## Probes of #24", "", "| probe | status | answer |", "| --- | ---: | --- |"]
    for name, status, body in rows:
        lines.append(f"| {name} | {status} | `{body.replace('|', '/')}` |")
    return "\n".join(lines) + "\n"


def main() -> None:
    args = _arguments()
    logging.getLogger("app").setLevel(logging.CRITICAL)  # 500s are counted, not printed
    sys.path.insert(0, str(args.backend.resolve()))
    os.environ["JETFIELD_ALLOWED_HOSTS"] = TEST_HOST
    commit = _commit()
    rows = probes()
    tally, code, seconds = fuzz(args.examples)
    text = report(args, commit, tally, code, seconds, rows)
    print(text)
    if args.out is not None:
        with args.out.open("a", encoding="utf-8") as out:
            out.write(text + "\n")


if __name__ == "__main__":
    main()
