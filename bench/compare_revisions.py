"""Run benchmarks of two revisions back to back, alternating, on one machine.

Each round runs every benchmark script once on the base revision (a temporary git worktree) and
once on the working tree, in turns (base, head, base, head, ...), so both meet the same phases
of the machine's load. Each revision runs its own copy of the script against its own backend
(``PYTHONPATH`` put before the editable install). The outputs are printed one after the other
and written to ``--out`` when given; compare the tables side by side.

Usage::

    .venv/bin/python bench/compare_revisions.py --base f3a8c79 --rounds 2 \\
        --run "bench_solve.py --quick" --run "bench_eval.py --quick" --out bench/results/x.md
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["main"]

ROOT = Path(__file__).resolve().parents[1]


def _run(tree: Path, command: str) -> str:
    script, *args = shlex.split(command)
    env = dict(os.environ, PYTHONPATH=str(tree / "backend"))
    started = time.strftime("%H:%M:%S UTC", time.gmtime())
    done = subprocess.run(
        [sys.executable, str(tree / "bench" / script), *args],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    status = "" if done.returncode == 0 else f" (exit {done.returncode}: {done.stderr[-2000:]})"
    return f"started {started}{status}\n\n{done.stdout}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, help="git revision to compare against")
    parser.add_argument("--run", action="append", required=True, help="script and its options")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--out", type=Path, help="also write the report here (markdown)")
    args = parser.parse_args(argv)
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    report = [f"# {args.base} (base) against the working tree at {head} (head)\n"]
    with tempfile.TemporaryDirectory(prefix="jetfield-base-") as tmp:
        base = Path(tmp) / "tree"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(base), args.base],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        try:
            for round_ in range(1, args.rounds + 1):
                for command in args.run:
                    for label, tree in (("base", base), ("head", ROOT)):
                        print(f"round {round_}: {label}: {command}", file=sys.stderr, flush=True)
                        output = _run(tree, command)
                        report.append(f"## round {round_}, {label}: `{command}`\n\n{output}")
        finally:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False
            )
    text = "\n".join(report)
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
