"""How well this machine runs two single-threaded processes at once, right now.

A fixed workload (a small matrix product and a pass over 16 MB of floats, one BLAS thread) is
timed in one process alone, then in two processes started together; the probe's speed-up is
2 x alone / the slower of the two. On a quiet machine whose cores are its own it is near 2.
Below that, the cores are shared with something this VM cannot see (other tenants, sibling
hyperthreads, memory bandwidth), and no two-worker run can beat it: the benchmarks that
compare one worker with two print it before and after each run.
"""

from __future__ import annotations

import os
import subprocess
import sys

_WORKLOAD = """
import time
import numpy as np
a = np.random.default_rng(0).random((400, 400))
b = np.random.default_rng(1).random(1 << 21)
started = time.perf_counter()
for _ in range({repeats}):
    a @ a
    np.sqrt(b * b + 1.0, out=b)
    b *= 0.5
print(time.perf_counter() - started)
"""


def _start(repeats: int) -> subprocess.Popen:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    code = _WORKLOAD.format(repeats=repeats)
    return subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, env=env, text=True
    )


def _seconds(process: subprocess.Popen) -> float:
    out, _ = process.communicate()
    if process.returncode != 0:
        raise RuntimeError(f"the scaling probe's workload failed (exit {process.returncode})")
    return float(out)


def two_process_scaling(repeats: int = 200) -> dict:
    """Seconds of the workload alone and of each of two at once, and the speed-up."""
    alone = _seconds(_start(repeats))
    pair = [_start(repeats), _start(repeats)]
    both = [_seconds(p) for p in pair]
    return {"alone": alone, "both": both, "speedup": 2 * alone / max(both)}


def scaling_line(repeats: int = 200) -> str:
    probe = two_process_scaling(repeats)
    both = " and ".join(f"{s:.2f}" for s in probe["both"])
    return (
        f"two processes at once: {probe['speedup']:.2f}x of one (the probe's workload "
        f"{probe['alone']:.2f} s alone, {both} s side by side)"
    )


if __name__ == "__main__":
    print(scaling_line())
