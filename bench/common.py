"""Shared helpers of the benchmark scripts: machine report, timing, memory, tables, inputs.

The scripts in ``bench/`` import this module by name, before numpy (they run
as ``.venv/bin/python bench/bench_*.py``, which puts ``bench/`` on ``sys.path``).
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import datetime
import glob
import json
import math
import os
import platform
import statistics
import sys
import time
import tracemalloc
from dataclasses import dataclass, field

# ``--blas-threads N`` has to reach OpenBLAS before numpy loads it, so it is
# applied here, on import; scripts import this module before anything else.
if "--blas-threads" in sys.argv[:-1]:
    os.environ["OPENBLAS_NUM_THREADS"] = sys.argv[sys.argv.index("--blas-threads") + 1]

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from steal import StealMeter  # noqa: E402

#: Rows of a markdown table: sequences of already formatted cells.
Row = list


# -- machine -----------------------------------------------------------------


def _openblas_libraries():
    """Bundled OpenBLAS libraries of numpy and scipy: (label, path, symbol suffix)."""
    site = os.path.dirname(os.path.dirname(np.__file__))
    found = []
    for label, pattern, suffix in (
        ("numpy", "numpy.libs/libscipy_openblas64_*.so", "64_"),
        ("scipy", "scipy.libs/libscipy_openblas-*.so", ""),
    ):
        for path in sorted(glob.glob(os.path.join(site, pattern))):
            found.append((label, path, suffix))
    return found


def blas_report() -> list[str]:
    """Which BLAS kernel (OpenBLAS core type) numpy and scipy run, and with how many threads.

    Uses threadpoolctl when it is installed; otherwise asks the bundled OpenBLAS
    libraries directly through ctypes (``openblas_get_corename``, the call
    threadpoolctl makes itself).
    """
    lines = []
    try:
        from threadpoolctl import threadpool_info  # noqa: PLC0415 (optional)
    except ImportError:
        lines.append("threadpoolctl: not installed in .venv; core type read through ctypes instead")
        threadpool_info = None
    if threadpool_info is not None:
        for info in threadpool_info():
            lines.append(
                f"threadpoolctl: {info.get('internal_api')} {info.get('version')} "
                f"core={info.get('architecture')} threads={info.get('num_threads')} "
                f"({os.path.basename(info.get('filepath', ''))})"
            )
        return lines
    for label, path, suffix in _openblas_libraries():
        try:
            lib = ctypes.CDLL(path)
            corename = getattr(lib, f"scipy_openblas_get_corename{suffix}")
            corename.restype = ctypes.c_char_p
            threads = getattr(lib, f"scipy_openblas_get_num_threads{suffix}")
            lines.append(
                f"{label} OpenBLAS: core={corename().decode()} threads={threads()} "
                f"({os.path.basename(path)})"
            )
        except (OSError, AttributeError) as exc:
            lines.append(f"{label} OpenBLAS: could not query {os.path.basename(path)} ({exc})")
    return lines


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_header() -> str:
    """Markdown lines naming the date, machine, library versions and BLAS kernel."""
    env = {
        k: os.environ[k]
        for k in (
            "OPENBLAS_CORETYPE",
            "OPENBLAS_L2_SIZE",
            "OPENBLAS_NUM_THREADS",
            "OMP_NUM_THREADS",
        )
        if k in os.environ
    }
    lines = [
        f"- date: {datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}",
        f"- machine: {os.cpu_count()} cores (nproc), {cpu_model()}, {_memory_total()}",
        f"- python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}",
        f"- {load_line()} at start",
        f"- BLAS environment: {env if env else 'no OPENBLAS_*/OMP_* variables set'}",
    ]
    lines += [f"- {line}" for line in blas_report()]
    lines.append(f"- {numba_line()}")
    lines.append(f"- {jetsolve_source_state()}")
    return "\n".join(lines)


def _memory_total() -> str:
    try:
        with open("/proc/meminfo") as fh:
            kb = int(fh.readline().split()[1])
        return f"{kb / 2**20:.0f} GiB RAM"
    except (OSError, ValueError, IndexError):
        return "RAM unknown"


def matmul_gflops(size: int = 2000, repeats: int = 5) -> float:
    """Measured float64 rate of a (size x size) @ (size x size) product, GFLOP/s.

    The rate is 2 size^3 / the median time of ``repeats`` products.
    """
    rng = np.random.default_rng(0)
    a = rng.random((size, size))
    b = rng.random((size, size))
    a @ b  # warm up the thread pool
    t = median_time(lambda: a @ b, repeats)
    return 2.0 * size**3 / t / 1e9


# -- timing and memory -------------------------------------------------------


def median_time(fn, repeats: int) -> float:
    """Median wall time (perf_counter) of ``repeats`` calls of ``fn``, seconds."""
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


@dataclass
class Timed:
    """Result of :func:`timed`: median wall time, every wall and CPU time, the last return value.

    ``cpu`` is the process CPU time (all threads) of each call: on a loaded
    machine it stays close to what a single-threaded call takes alone, while
    the wall time grows with the load.
    """

    median: float
    times: list = field(default_factory=list)
    value: object = None
    cpu: list = field(default_factory=list)

    @property
    def cpu_median(self) -> float:
        return statistics.median(self.cpu)


def timed(fn, repeats: int) -> Timed:
    """Call ``fn`` ``repeats`` times; keep every wall time, CPU time and the last result."""
    times, cpu, value = [], [], None
    for _ in range(max(1, repeats)):
        c0 = time.process_time()
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return Timed(statistics.median(times), times, value, cpu)


def _status_kb(key: str) -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise KeyError(key)


def _malloc_trim() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").malloc_trim(0)


def _can_reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        _status_kb("VmHWM")
        return True
    except (OSError, KeyError):
        return False


#: How :class:`PeakMemory` measures, for table captions.
MEMORY_METHOD = (
    "peak RSS increase: VmHWM (reset through /proc/self/clear_refs just before the call, "
    "after malloc_trim) minus VmRSS before it"
    if _can_reset_hwm()
    else "tracemalloc peak (numpy buffers and Python objects only; "
    "LAPACK/SuperLU work space not counted)"
)


@dataclass
class PeakMemory:
    """Context manager measuring the peak memory a block adds (``bytes`` after exit)."""

    bytes: int = 0

    def __enter__(self):
        self._rss = MEMORY_METHOD.startswith("peak RSS")
        if self._rss:
            _malloc_trim()
            with open("/proc/self/clear_refs", "w") as fh:
                fh.write("5")
            self._before = _status_kb("VmRSS")
        else:
            tracemalloc.start()
        return self

    def __exit__(self, *exc):
        if self._rss:
            self.bytes = max(0, _status_kb("VmHWM") - self._before) * 1024
        else:
            self.bytes = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        return False


# -- formatting --------------------------------------------------------------


def fmt_time(seconds: float | None) -> str:
    if seconds is None or not np.isfinite(seconds):
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f} ms"
    if seconds < 120.0:
        return f"{seconds:.2f} s"
    return f"{seconds:.0f} s ({seconds / 60:.1f} min)"


def fmt_bytes(n: float | None) -> str:
    if n is None:
        return "-"
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n:.0f} B"


def fmt_count(n: float) -> str:
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(n) >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.3g}"


def fmt_sci(x: float | None) -> str:
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.1e}"


def fmt_ratio(baseline: float | None, ours: float | None) -> str:
    """Speed-up baseline / ours, e.g. '12.3x'; '-' when either is missing."""
    if baseline is None or ours is None or ours <= 0:
        return "-"
    return f"{baseline / ours:.3g}x"


def markdown_table(headers: list[str], rows: list[Row]) -> str:
    cells = [[str(c) for c in row] for row in rows]
    widths = [
        max(len(h), *(len(r[k]) for r in cells)) if cells else len(h) for k, h in enumerate(headers)
    ]
    out = ["| " + " | ".join(h.ljust(w) for h, w in zip(headers, widths)) + " |"]
    out.append("| " + " | ".join("-" * w for w in widths) + " |")
    out += ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in cells]
    return "\n".join(out)


def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument(
        "--quick",
        action="store_true",
        help="small sizes only (a few seconds): checks that the script runs",
    )
    p.add_argument(
        "--profile",
        action="store_true",
        help="also print a cProfile summary of the largest jetsolve case",
    )
    p.add_argument(
        "--blas-threads",
        type=int,
        metavar="N",
        help="set OPENBLAS_NUM_THREADS=N for this run (read before numpy is imported; see README)",
    )
    p.add_argument(
        "--full-limit",
        type=float,
        default=60.0,
        metavar="SECONDS",
        help="run a large grid in full only when a probe predicts at most this long; "
        "else time a fraction of its planes and extrapolate (default 60)",
    )
    return p


#: Since this module was imported (the script's start): see load_line.
_SINCE_START = StealMeter()


def load_line() -> str:
    """The 1/5/15-minute load averages and the CPU time the hypervisor stole since the script
    started (other work on the machine, or on the host, skews timings)."""
    one, five, fifteen = os.getloadavg()
    return (
        f"load average {one:.2f} / {five:.2f} / {fifteen:.2f} "
        f"(1 / 5 / 15 min, {os.cpu_count()} cores); "
        f"since the start, {_SINCE_START.describe()}"
    )


def profile_call(fn, top: int = 15) -> str:
    """cProfile summary (cumulative time, ``top`` lines) of one call of ``fn``."""
    import cProfile  # noqa: PLC0415
    import io  # noqa: PLC0415
    import pstats  # noqa: PLC0415

    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(top)
    return buf.getvalue()


# -- inputs ------------------------------------------------------------------


def edited(scene: dict, k: int) -> dict:
    """The scene with particle k mod n nudged (a drag step), deterministic in k."""
    out = json.loads(json.dumps(scene))
    p = out["particles"][k % len(out["particles"])]
    angle = 0.7 * k
    p["position"][0] += 0.05 * np.cos(angle)
    p["position"][1] += 0.05 * np.sin(angle)
    return out


def helix_at_spacing(n: int, spacing: float, radius: float, pitch: float):
    """n points on a helix (axis z) whose consecutive points are exactly ``spacing`` apart.

    Returns
    -------
    positions : ndarray, shape (n, 3)
    tangents : ndarray, shape (n, 3), unit
    """
    # Chord between parameters t and t + h: sqrt((2 R sin(h/2))^2 + (b h)^2), b = pitch / 2 pi.
    b = pitch / (2.0 * np.pi)
    lo, hi = 0.0, 2.0 * np.pi
    for _ in range(200):  # bisection; the chord grows with h on (0, 2 pi) for these sizes
        h = 0.5 * (lo + hi)
        chord = np.hypot(2.0 * radius * np.sin(0.5 * h), b * h)
        lo, hi = (h, hi) if chord < spacing else (lo, h)
    t = np.arange(n) * 0.5 * (lo + hi)
    pos = np.stack([radius * np.cos(t), radius * np.sin(t), b * t], axis=1)
    tan = np.stack([-radius * np.sin(t), radius * np.cos(t), np.full(n, b)], axis=1)
    return pos, tan / np.linalg.norm(tan, axis=1, keepdims=True)


def spiral_at_spacing(n: int, spacing: float, r0: float, separation: float):
    """n points on the Archimedean spiral r = r0 + separation * theta / 2 pi, chords = spacing.

    Consecutive points are exactly ``spacing`` apart.

    Returns
    -------
    positions : ndarray, shape (n, 2)
    tangents : ndarray, shape (n, 2), unit
    """
    b = separation / (2.0 * np.pi)
    theta = np.zeros(n)
    for k in range(1, n):
        prev = theta[k - 1]
        r_prev = r0 + b * prev
        x0, y0 = r_prev * math.cos(prev), r_prev * math.sin(prev)
        lo, hi = prev, prev + 2.0 * spacing / r_prev  # the chord at hi exceeds spacing
        for _ in range(60):  # bisection on the chord length
            mid = 0.5 * (lo + hi)
            r_mid = r0 + b * mid
            chord = math.hypot(r_mid * math.cos(mid) - x0, r_mid * math.sin(mid) - y0)
            lo, hi = (mid, hi) if chord < spacing else (lo, mid)
        theta[k] = 0.5 * (lo + hi)
    r = r0 + b * theta
    pos = np.stack([r * np.cos(theta), r * np.sin(theta)], axis=1)
    tan = np.stack(
        [b * np.cos(theta) - r * np.sin(theta), b * np.sin(theta) + r * np.cos(theta)], axis=1
    )
    return pos, tan / np.linalg.norm(tan, axis=1, keepdims=True)


def trace_free(matrices: np.ndarray) -> np.ndarray:
    d = matrices.shape[-1]
    return matrices - (np.trace(matrices, axis1=-2, axis2=-1) / d)[..., None, None] * np.eye(d)


def random_jets(n: int, dim: int, box: float, seed: int = 0, one_jets: bool = True):
    """n particles uniform in [0, box]^dim with standard-normal p and trace-free mu (or None).

    Returns
    -------
    positions (n, dim), momenta (n, dim), mu (n, dim, dim) or None
    """
    rng = np.random.default_rng(seed)
    q = rng.uniform(0.0, box, (n, dim))
    p = rng.standard_normal((n, dim))
    mu = trace_free(rng.standard_normal((n, dim, dim))) if one_jets else None
    return q, p, mu


def lattice_jets(per_axis: int, spacing: float, seed: int = 0, one_jets: bool = True):
    """per_axis^3 particles on a cubic lattice at ``spacing``, random p (and trace-free mu)."""
    g = np.arange(per_axis) * spacing
    q = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    p = rng.standard_normal(q.shape)
    mu = trace_free(rng.standard_normal((q.shape[0], 3, 3))) if one_jets else None
    return q, p, mu


def evenly_spaced(total: int, count: int) -> np.ndarray:
    """``count`` indices spread evenly over range(total) (cell centres of count equal bins)."""
    count = max(1, min(total, count))
    return np.unique(((np.arange(count) + 0.5) * total / count).astype(int))


# -- measuring a fraction of a large job -----------------------------------------


@dataclass
class FractionTiming:
    """Wall time of a job made of equal units (grid planes or slabs), maybe extrapolated.

    Attributes
    ----------
    units : ndarray of int
        The units that were run for ``seconds_measured``.
    total_units : int
    seconds_measured : float
    value : object
        What the job returned for ``units``.
    """

    units: np.ndarray
    total_units: int
    seconds_measured: float
    value: object = None
    cpu_measured: float = float("nan")

    @property
    def extrapolated(self) -> bool:
        return self.units.size < self.total_units

    @property
    def seconds_full(self) -> float:
        """Measured time, scaled by total_units / units run when only a fraction ran."""
        return self.seconds_measured * self.total_units / self.units.size

    @property
    def cpu_full(self) -> float:
        """Process CPU time, scaled the same way."""
        return self.cpu_measured * self.total_units / self.units.size

    def describe(self, unit_name: str) -> str:
        if not self.extrapolated:
            return f"full run ({self.total_units} {unit_name})"
        return (
            f"EXTRAPOLATED: {self.units.size} of {self.total_units} {unit_name} (evenly spaced) "
            f"run, time x {self.total_units / self.units.size:.3g}"
        )


def time_fraction(
    job, total_units: int, full_limit: float, slab_target: float, include: int | None = None
) -> FractionTiming:
    """Run ``job(units)`` on all units if a probe predicts <= ``full_limit`` s, else on a fraction.

    The probe runs one unit (``include`` if given, else the middle one); when
    the prediction is too long, about ``slab_target`` seconds' worth of evenly
    spaced units (plus ``include``) run and the time is extrapolated linearly in
    the number of units.  ``units`` passed to ``job`` are sorted.
    """
    probe = np.array([total_units // 2 if include is None else include])
    c0 = time.process_time()
    t0 = time.perf_counter()
    value = job(probe)
    t_probe = time.perf_counter() - t0
    c_probe = time.process_time() - c0
    predicted = t_probe * total_units
    if predicted <= full_limit:
        units = np.arange(total_units)
    else:
        units = evenly_spaced(total_units, max(1, int(total_units * slab_target / predicted)))
        if include is not None:
            units = np.union1d(units, [include])
        if units.size == 1:
            return FractionTiming(probe, total_units, t_probe, value, c_probe)
    c0 = time.process_time()
    t0 = time.perf_counter()
    value = job(units)
    return FractionTiming(
        units, total_units, time.perf_counter() - t0, value, time.process_time() - c0
    )


# -- jetsolve field backends ---------------------------------------------------------


def field_backends() -> list[str]:
    """Evaluation backends of ``JetField`` the benchmarks compare: the numpy reference and numba."""
    return ["numpy", "numba"]


def make_field(positions, momenta, mu, sigma, *, tol: float = 1e-9, backend: str = "numpy"):
    """A JetField on the given backend."""
    from jetsolve.field.jet_field import JetField

    return JetField(positions, momenta, mu, sigma, tol=tol, backend=backend)


def numba_line() -> str:
    import numba  # noqa: PLC0415

    return (
        f"numba {numba.__version__}: {numba.get_num_threads()} threads, "
        f"threading layer {numba.config.THREADING_LAYER!r}"
    )


def jetsolve_source_state() -> str:
    """Commit of the checkout and whether backend/jetsolve differs from it (read-only git calls)."""
    import subprocess  # noqa: PLC0415

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        head = subprocess.run(
            ["git", "-C", root, "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "--no-optional-locks", "-C", root, "status", "--porcelain", "--",
             "backend/jetsolve"],
            capture_output=True, text=True, check=True,
        ).stdout.split("\n")  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "jetsolve source: git state unknown"
    changed = [os.path.basename(line[3:].rstrip("/")) for line in dirty if line.strip()]
    if not changed:
        return f"jetsolve source: commit {head}, backend/jetsolve clean"
    return f"jetsolve source: commit {head} + uncommitted changes in {', '.join(changed)}"


def warm_up_backends() -> str:
    """Load (or compile) the numba kernels once, so no timed call pays for it; says how long."""
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for dim in (2, 3):
        q = rng.uniform(0.0, 4.0, (20, dim))
        pts = rng.uniform(0.0, 4.0, (50, dim))
        for mu in (None, trace_free(rng.standard_normal((20, dim, dim)))):
            for tol in (1e-9, 0.0):
                f = make_field(q, rng.standard_normal((20, dim)), mu, 1.0, tol=tol, backend="numba")
                f.velocity(pts)
                f.velocity_and_gradient(pts)
    return f"numba kernels loaded/compiled before timing: {fmt_time(time.perf_counter() - t0)}"
