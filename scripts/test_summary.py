"""Closing summary of ``npm test``: one row per suite, then the totals.

Arguments are ``name:exit_code:junit_report:seconds`` (report ``-`` for a check without
tests, such as the type check). A suite fails when its exit code is non-zero, its report
is missing, or it ran no test. Exits 1 when anything failed.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple


class SuiteResult(NamedTuple):
    name: str
    exit_code: int
    seconds: int
    passed: int
    failed: int
    skipped: int
    problem: str


def _counts(report: Path) -> tuple[int, int, int]:
    root = ET.parse(report).getroot()
    suites = [root] if root.tag == "testsuite" else root.iter("testsuite")
    tests = failed = skipped = 0
    for suite in suites:
        tests += int(suite.get("tests", 0))
        failed += int(suite.get("failures", 0)) + int(suite.get("errors", 0))
        skipped += int(suite.get("skipped", 0))
    return tests - failed - skipped, failed, skipped


def evaluate(arg: str) -> SuiteResult:
    """Parse one ``name:exit_code:report:seconds`` argument into a result."""
    name, code, report, seconds = arg.rsplit(":", 3)
    exit_code = int(code)
    passed = failed = skipped = 0
    problem = ""
    if report != "-":
        path = Path(report)
        if path.is_file():
            try:
                passed, failed, skipped = _counts(path)
            except ET.ParseError as exc:
                problem = f"unreadable report {report}: {exc}"
        else:
            problem = f"no report written ({report})"
        if not problem and passed + failed == 0:
            problem = "ran no test"
    if exit_code != 0 and not problem:
        problem = f"exit code {exit_code}"
    if failed and not problem:
        problem = f"{failed} failed"
    return SuiteResult(name, exit_code, int(seconds), passed, failed, skipped, problem)


def main(args: list[str]) -> int:
    results = [evaluate(a) for a in args]
    print("\n──────── npm test summary ────────")
    for r in results:
        verdict = "FAIL" if r.problem else "ok"
        counts = (
            ""
            if r.passed + r.failed + r.skipped == 0
            else (f"{r.passed} passed, {r.failed} failed, {r.skipped} skipped")
        )
        detail = f"  ({r.problem})" if r.problem else ""
        print(f"  {verdict:4}  {r.name:10} {counts:38} {r.seconds:4d} s{detail}")
    failing = [r.name for r in results if r.problem]
    passed = sum(r.passed for r in results)
    failed = sum(r.failed for r in results) + sum(1 for r in results if r.problem and not r.failed)
    skipped = sum(r.skipped for r in results)
    print("  " + ("FAILED: " + ", ".join(failing) if failing else "all suites passed"))
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
