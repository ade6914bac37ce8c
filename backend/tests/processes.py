"""Waiting for a child process to end, for tests that kill or close one (OpenVDB writers)."""

from __future__ import annotations

import time


def gone(pid: int) -> bool:
    """The process has ended (absent, or a zombie nobody reaped yet)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


def wait_until_gone(pid: int, timeout: float = 30.0) -> bool:
    """Poll until ``pid`` has ended or ``timeout`` seconds pass; whether it ended."""
    deadline = time.monotonic() + timeout
    while not gone(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    return gone(pid)
