"""CPU time the hypervisor took from this VM ("steal" in /proc/stat).

On a shared VM it can swing a benchmark a lot: under sustained load the host takes a large
share of a core. Scripts print it next to their timings so a slow run can be told from a slow
change (bench/README.md, "Before you run one"). Only the standard library: /proc/stat is text.
"""

from __future__ import annotations


def cpu_ticks() -> tuple[int, int] | None:
    """(stolen, total) CPU ticks of the whole machine since boot, or None off Linux."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    # user nice system idle iowait irq softirq steal [guest guest_nice: already in user / nice]
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


class StealMeter:
    """The stolen share of the machine's CPU time since it was made (or last restarted)."""

    def __init__(self) -> None:
        self.restart()

    def restart(self) -> None:
        self._start = cpu_ticks()

    def share(self) -> float | None:
        """Stolen / all CPU ticks since the start (0 before a tick has passed); None off Linux."""
        now = cpu_ticks()
        if now is None or self._start is None:
            return None
        elapsed = now[1] - self._start[1]
        return (now[0] - self._start[0]) / elapsed if elapsed > 0 else 0.0

    def describe(self) -> str:
        """ "stolen by the hypervisor: 12 % of the machine's CPU time" (or that it is unknown)."""
        share = self.share()
        if share is None:
            return "stolen by the hypervisor: unknown (no /proc/stat)"
        return f"stolen by the hypervisor: {100 * share:.0f} % of the machine's CPU time"
