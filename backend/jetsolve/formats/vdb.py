"""OpenVDB through the official binding, run in the system Python in a subprocess.

Why a subprocess: the binding we can install is Debian's ``python3-openvdb``
10.0.1 (with ``libopenvdb-tools`` for ``vdb_print``).  It lives in the system
Python (``/usr/bin/python3``, 3.11 with Debian's numpy 1.24) and is compiled
against numpy 1.x, so it cannot be imported next to our numpy 2 (``_ARRAY_API
not found``).  Pinning the whole project to numpy < 2 for one output format
would hold back everything else (numba, scipy), and no numpy-2 build of the
binding is on PyPI.  So :mod:`._vdb_worker` (stdlib + numpy + pyopenvdb, no
jetsolve) does the OpenVDB work under the system interpreter; the grid goes
there and back as a raw little-endian float32 file in a temporary folder, the
description as JSON.  That costs one interpreter start per file, so a sequence writes through
one :class:`VdbWriter`: a worker started once, frames streamed to it over its stdin (a JSON
line, then the raw float32 bytes) and answered on its stdout.  While a writer is open (``with
VdbWriter():``), :func:`write_vdb` in the same thread or task goes through it, so callers that
write one frame at a time (``export_field``) need not know about it.

The interpreter is ``$JETFIELD_VDB_PYTHON`` or ``/usr/bin/python3``.  When it
or the binding is missing, :func:`vdb_status` says why and writing or reading
raises :class:`VdbUnavailable` (the CLI exits 2, the API answers 503).

Grids written: ``Vec3SGrid`` named per preset (``vel`` / ``velocity``), class
unknown (never staggered), vector type contravariant-relative, background 0,
a linear transform with voxel size h per axis that puts voxel (0, 0, 0)'s
centre at bounds_min + h/2, pruned with tolerance ``PRUNE_TOLERANCE`` x max |u|.
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import os
import selectors
import subprocess
import tempfile
import time
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from jetsolve.formats.grid import ExportGrid, ImportedField

__all__ = [
    "WORKER",
    "PYTHON_ENV",
    "DEFAULT_PYTHON",
    "PRUNE_TOLERANCE",
    "INSTALL_HINT",
    "VdbUnavailable",
    "VdbStatus",
    "VdbWriter",
    "active_writer",
    "interpreter",
    "vdb_status",
    "write_vdb",
    "read_vdb",
]

WORKER = Path(__file__).with_name("_vdb_worker.py")
PYTHON_ENV = "JETFIELD_VDB_PYTHON"
DEFAULT_PYTHON = "/usr/bin/python3"
#: Values within this fraction of max |u| of the background (0) become inactive.
PRUNE_TOLERANCE = 1e-7
INSTALL_HINT = (
    "install the Debian packages python3-openvdb and libopenvdb-tools (scripts/setup.sh does)"
)


class VdbUnavailable(RuntimeError):
    """The OpenVDB binding cannot be run here; the message says why."""


class VdbStatus(NamedTuple):
    """Whether VDB files can be written and read, and why not."""

    available: bool
    reason: str
    interpreter: str
    version: str | None


def interpreter() -> str:
    """The system Python that has the binding."""
    return os.environ.get(PYTHON_ENV) or DEFAULT_PYTHON


def _worker_env() -> dict:
    return {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}


def _run(command: str, request: dict, python: str, timeout: float = 600.0) -> dict:
    env = _worker_env()
    try:
        proc = subprocess.run(
            [python, "-I", str(WORKER), command],
            input=json.dumps(request),
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
        )
    except FileNotFoundError:
        raise VdbUnavailable(
            f"OpenVDB needs the system Python {python}, which does not exist: {INSTALL_HINT}"
        ) from None
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"the OpenVDB worker did not finish within {timeout:g} s") from None
    try:
        answer = json.loads(proc.stdout)
    except json.JSONDecodeError:
        tail = (proc.stderr or "").strip().splitlines()[-1:] or [f"exit status {proc.returncode}"]
        raise VdbUnavailable(f"the OpenVDB worker under {python} failed: {tail[0]}") from None
    return answer


@lru_cache(maxsize=4)
def _status_for(python: str) -> VdbStatus:
    try:
        answer = _run("probe", {}, python, timeout=60.0)
    except (VdbUnavailable, RuntimeError) as exc:
        return VdbStatus(False, str(exc), python, None)
    if "error" in answer:
        error = answer["error"]
        if "ModuleNotFoundError" in error or "ImportError" in error:
            return VdbStatus(
                False,
                f"the OpenVDB Python binding is not installed for {python} ({error}): "
                f"{INSTALL_HINT}",
                python,
                None,
            )
        return VdbStatus(
            False, f"the OpenVDB binding under {python} does not load: {error}", python, None
        )
    return VdbStatus(
        True,
        f"OpenVDB {answer['version']} via {python} (numpy {answer['numpy']})",
        python,
        answer["version"],
    )


def vdb_status() -> VdbStatus:
    """Probe (once per interpreter, cached) whether the binding runs."""
    return _status_for(interpreter())


def _require() -> str:
    status = vdb_status()
    if not status.available:
        raise VdbUnavailable(f"VDB is unavailable: {status.reason}")
    return status.interpreter


def write_vdb(path, grid: ExportGrid) -> dict:
    """Write a 3D ``grid`` as one Vec3SGrid named ``grid.grid_name``.

    Returns
    -------
    dict
        The worker's answer: ``active_voxels`` after pruning and the worker's
        ``peak_rss_bytes``.

    Raises
    ------
    VdbUnavailable
        The binding cannot run here.
    """
    request, v = _write_request(path, grid)
    writer = _ACTIVE.get()
    if writer is not None:
        return writer.write_request(request, v)
    python = _require()
    with tempfile.TemporaryDirectory(prefix="jetfield-vdb-") as tmp:
        raw = Path(tmp) / "grid.f32"
        v.tofile(raw)
        answer = _run("write", {**request, "raw": str(raw)}, python)
    if "error" in answer:
        raise ValueError(f"OpenVDB could not write {path}: {answer['error']}")
    return answer


def _write_request(path, grid: ExportGrid) -> tuple[dict, np.ndarray]:
    """The worker's write request (without the array) and the array as little-endian float32."""
    v = grid.velocity
    if v.ndim != 4:
        raise ValueError(f"VDB needs a 3D grid (NX, NY, NZ, 3), got {v.shape}")
    peak = float(np.abs(v).max(initial=0.0))
    meta = {
        "up_axis": grid.up_axis,
        "handedness": grid.handedness,
        "units": grid.units,
        "creator": "jetfield",
    }
    request = {
        "shape": list(v.shape),
        "path": str(Path(path).resolve()),
        "name": grid.grid_name,
        "voxel_size": [float(h) for h in grid.spacing],
        "origin": [float(x) for x in grid.bounds_min + 0.5 * grid.spacing],
        "tolerance": PRUNE_TOLERANCE * peak,
        "metadata": meta,
    }
    return request, np.ascontiguousarray(v, dtype="<f4")


#: The writer open in this thread or task, which :func:`write_vdb` uses instead of a new worker.
_ACTIVE: contextvars.ContextVar[VdbWriter | None] = contextvars.ContextVar(
    "jetfield_vdb_writer", default=None
)


def active_writer() -> VdbWriter | None:
    """The :class:`VdbWriter` open in this thread or task, if any."""
    return _ACTIVE.get()


class VdbWriter:
    """One long-lived OpenVDB worker for many files (a sequence's frames).

    ``with VdbWriter() as writer:`` starts the worker and makes :func:`write_vdb` in this
    thread or task use it; leaving the block closes the worker's stdin, so it ends, and waits for
    it (killing it after ``close_timeout`` s). The worker also ends when this process dies (its
    stdin closes). Each file is written under a temporary name and renamed; a file the worker
    refuses raises ValueError, a worker that died or hangs raises :class:`VdbUnavailable` with
    the last line it printed, and every later write fails the same way.

    Raises
    ------
    VdbUnavailable
        On entry, when the binding cannot run here.
    """

    def __init__(self, *, timeout: float = 600.0, close_timeout: float = 10.0):
        self.timeout, self.close_timeout = timeout, close_timeout
        self._proc: subprocess.Popen | None = None
        self._stderr = None
        self._token = None
        self._broken: str | None = None

    @property
    def pid(self) -> int | None:
        """The worker's process id while it runs."""
        return None if self._proc is None else self._proc.pid

    def __enter__(self) -> VdbWriter:
        python = _require()
        self._stderr = tempfile.TemporaryFile()
        try:
            self._proc = subprocess.Popen(
                [python, "-I", str(WORKER), "serve"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=self._stderr,
                env=_worker_env(),
            )
        except FileNotFoundError:
            self._stderr.close()
            raise VdbUnavailable(
                f"OpenVDB needs the system Python {python}, which does not exist: {INSTALL_HINT}"
            ) from None
        self._token = _ACTIVE.set(self)
        return self

    def __exit__(self, *exc_info) -> None:
        if self._token is not None:
            _ACTIVE.reset(self._token)
            self._token = None
        self.close()

    def close(self) -> None:
        """End the worker (idempotent)."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        with contextlib.suppress(OSError):  # it died already
            proc.stdin.close()
        try:
            proc.wait(timeout=self.close_timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        self._stderr.close()

    def write(self, path, grid: ExportGrid) -> dict:
        """Write ``grid`` to ``path`` through the worker; the answer as :func:`write_vdb`'s."""
        return self.write_request(*_write_request(path, grid))

    def write_request(self, request: dict, array: np.ndarray) -> dict:
        if self._broken is not None:
            raise VdbUnavailable(self._broken)
        if self._proc is None:
            raise RuntimeError("the VDB writer is not open (use it in a with block)")
        data = memoryview(np.ascontiguousarray(array)).cast("B")  # sent as is, not copied
        header = json.dumps({**request, "bytes": data.nbytes}).encode() + b"\n"
        try:
            self._proc.stdin.write(header)
            self._proc.stdin.write(data)
            self._proc.stdin.flush()
            line = self._answer_line()
        except (BrokenPipeError, EOFError, TimeoutError) as exc:
            self._broken = self._failure(request["path"], exc)
            raise VdbUnavailable(self._broken) from None
        answer = json.loads(line)
        if "error" in answer:
            raise ValueError(f"OpenVDB could not write {request['path']}: {answer['error']}")
        return answer

    def _answer_line(self) -> bytes:
        """One line of the worker's stdout, within ``timeout`` seconds."""
        stream = self._proc.stdout
        deadline = time.monotonic() + self.timeout
        chunks = []
        with selectors.DefaultSelector() as selector:
            selector.register(stream, selectors.EVENT_READ)
            while True:
                left = deadline - time.monotonic()
                if left <= 0 or not selector.select(left):
                    raise TimeoutError(f"no answer within {self.timeout:g} s")
                chunk = os.read(stream.fileno(), 65536)
                if not chunk:
                    raise EOFError("it ended")
                chunks.append(chunk)
                if chunk.endswith(b"\n"):
                    return b"".join(chunks)

    def _failure(self, path: str, exc: BaseException) -> str:
        code = self._proc.poll()
        self._stderr.seek(0)
        lines = self._stderr.read().decode(errors="replace").strip().splitlines()
        said = f": {lines[-1]}" if lines else ""
        how = f"ended with exit status {code}" if code is not None else str(exc)
        return f"the OpenVDB worker (pid {self._proc.pid}) {how} while writing {path}{said}"


def read_vdb(path, *, name: str | None = None) -> ImportedField:
    """Read the first Vec3SGrid of a VDB file, or the one called ``name``.

    The extent is the one the file's jetfield metadata records, else the
    active voxels' bounding box; the transform must be linear and axis-aligned.
    """
    python = _require()
    if not Path(path).is_file():
        raise ValueError(f"{path}: no such file")
    with tempfile.TemporaryDirectory(prefix="jetfield-vdb-") as tmp:
        raw = Path(tmp) / "grid.f32"
        answer = _run(
            "read", {"path": str(Path(path).resolve()), "name": name, "raw": str(raw)}, python
        )
        if "error" in answer:
            raise ValueError(f"{path}: {answer['error']}")
        shape = tuple(answer["shape"])
        v = np.fromfile(raw, dtype="<f4").reshape(*shape, 3).astype(np.float64)
    axes = np.array(answer["axes"])
    if not answer["linear"] or not np.allclose(
        axes, np.diag(np.diag(axes)), atol=1e-12 * np.abs(axes).max()
    ):
        raise ValueError(
            f"{path}: grid {answer['name']!r} has a transform that is not linear and axis-aligned"
        )
    h = np.diag(axes)
    if np.any(h <= 0):
        raise ValueError(
            f"{path}: grid {answer['name']!r} has a mirrored transform (voxel size {h.tolist()})"
        )
    lo = np.array(answer["origin"]) - 0.5 * h
    hi = lo + h * np.array(shape)
    meta = {
        "format": "vdb",
        "grid_name": answer["name"],
        "grid_class": answer["grid_class"],
        "vector_type": answer["vector_type"],
    }
    meta.update(
        {
            k: answer["metadata"][k]
            for k in ("up_axis", "handedness", "units")
            if k in answer["metadata"]
        }
    )
    return ImportedField(v, lo, hi, "cell", meta)
