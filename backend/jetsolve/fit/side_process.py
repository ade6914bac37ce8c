"""One call run in a spawned process while the caller works on something else.

Why a process and not a thread: the order sweeps of a ratio fit are BLAS-bound at one BLAS
thread (what the ``jetsolve`` CLI runs with), and two threads share one OpenBLAS and the GIL
(LAPACK's ``trtri`` holds it).  bench/bench_projection.py measures the sweeps side by side.
Spawned, not forked: the caller may be running numba's and Dask's threads.

The call gets ``should_stop`` and ``progress`` keywords like every long computation here:
the caller's cancel reaches it through an event, its progress comes back through a shared
number.  A process that ends without a result (killed, out of memory) raises
:class:`SideProcessLost`, so the caller can do the work itself.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable

from jetsolve.errors import Cancelled

__all__ = ["SideProcess", "SideProcessLost", "can_spawn"]

#: Seconds between looks at the caller's cancel while waiting for the result.
POLL_SECONDS = 0.1
#: Seconds a cancelled process has to stop on its own before it is terminated.
STOP_GRACE_SECONDS = 5.0


class SideProcessLost(RuntimeError):
    """The process ended without sending a result."""


def can_spawn() -> bool:
    """Whether this process may start one (a daemonic process, e.g. a Dask worker's, may not)."""
    return not multiprocessing.current_process().daemon


def _child_main(conn, fn, args, stop, fraction) -> None:
    def progress(f: float) -> None:
        fraction.value = float(f)

    try:
        value = fn(*args, should_stop=stop.is_set, progress=progress)
        message = ("ok", value)
    except BaseException as exc:  # every failure goes back to the caller
        message = ("error", exc)
    try:
        conn.send(message)
    except Exception as exc:  # an unpicklable result or error
        conn.send(("error", RuntimeError(f"the side process's result could not be sent: {exc}")))
    conn.close()


class SideProcess:
    """``fn(*args, should_stop=..., progress=...)`` in a spawned process.

    ``fn`` and ``args`` must pickle (``fn`` a module-level function).  Use :meth:`result`
    to wait for the value (or the exception the call raised), :meth:`cancel` to stop it.
    """

    def __init__(self, fn: Callable, args: tuple):
        ctx = multiprocessing.get_context("spawn")
        self._stop = ctx.Event()
        self._fraction = ctx.Value("d", 0.0, lock=False)
        self._conn, child_conn = ctx.Pipe(duplex=False)
        self._process = ctx.Process(
            target=_child_main,
            args=(child_conn, fn, args, self._stop, self._fraction),
            daemon=True,
            name="jetsolve-side",
        )
        self._process.start()
        child_conn.close()

    @property
    def fraction(self) -> float:
        """The call's last reported progress, 0 to 1."""
        return float(self._fraction.value)

    def result(
        self,
        should_stop: Callable[[], bool] | None = None,
        progress: Callable[[float], None] | None = None,
    ):
        """Wait for the call's value; raise what it raised, Cancelled when ``should_stop``
        says so (the process is stopped first), SideProcessLost when it died."""
        try:
            while not self._conn.poll(POLL_SECONDS):
                if should_stop is not None and should_stop():
                    self.cancel()
                    raise Cancelled("fit was cancelled")
                if progress is not None:
                    progress(self.fraction)
                if not self._process.is_alive() and not self._conn.poll():
                    raise SideProcessLost(
                        f"the side process ended without a result (exit code "
                        f"{self._process.exitcode})"
                    )
            status, value = self._conn.recv()
        except EOFError:  # the pipe closed with the process: wait for its exit code
            self._process.join(STOP_GRACE_SECONDS)
            raise SideProcessLost(
                f"the side process ended without a result (exit code {self._process.exitcode})"
            ) from None
        self._process.join()
        if status == "error":
            raise value
        return value

    def cancel(self) -> None:
        """Ask the call to stop, then terminate the process if it has not within the grace."""
        self._stop.set()
        self._process.join(STOP_GRACE_SECONDS)
        if self._process.is_alive():
            self._process.terminate()
            self._process.join()
        self._conn.close()

    @property
    def alive(self) -> bool:
        return self._process.is_alive()
