"""One revision's work: solve, coarse pass, full set, done; run in a worker thread.

An interactive revision (a drag step) holds its full set back after the coarse pass
(``hold_full_s``) and never starts it when a newer revision arrives meanwhile.

The job never touches the WebSocket: it hands each outgoing message to ``emit``
(thread-safe) and polls its stop event between batches (and, inside the
integrator, between chunks of steps), so a newer revision stops it quickly.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from app.core.errors import INTERNAL_ERROR_MESSAGE
from app.models.session import done_message, error_message, solve_message
from app.session.binary import encode_batch
from jetsolve import (
    PreviewSettings,
    SceneError,
    iter_progressive_batches,
    kernel_threads,
    parse_scene,
    solve_scene,
)

logger = logging.getLogger("app.session")

#: numba threads of a revision's kernels, by scene dimension (None: all). 2D work is sequential
#: (evenly spaced lines are placed one after another) but for small parallel kernels (grid
#: build, coarse pass), and those wait for a second core that the event loop and the browser
#: share: one thread finishes a 2D revision sooner (bench/bench_session.py). 3D traces its
#: lines in parallel.
KERNEL_THREADS = {2: 1, 3: None}

Emit = Callable[[int, object], None]
"""``emit(revision, payload)``: a JSON-ready dict, JSON text (str) or the bytes of a batch."""


@dataclass
class Job:
    """The work for one revision.

    ``doc`` is the scene document as received; ``max_particles`` bounds the particles
    it expands to (elements included); ``received`` is the ``clock()`` of the message's
    arrival, and ``done`` reports the time from then (``elapsedMs``).
    ``dropped`` returns the session's count of dropped revisions when ``done`` is sent.
    """

    revision: int
    doc: dict
    max_particles: int
    settings: PreviewSettings
    coarse_count: int
    batch_size: int
    received: float
    dropped: Callable[[], int]
    clock: Callable[[], float] = time.perf_counter
    flush: Callable[[], None] | None = None
    """Blocks until everything emitted so far was handed to the socket (or a short timeout).

    Called after the coarse batch: the full pass's compiled kernels may hold the GIL for a
    while, and the first lines must not wait behind them."""
    encode_solve: Callable[[dict], str] | None = None
    """Turns the solve message into JSON text in this thread (``SolveTextEncoder.encode``), so the
    event loop does not; a ValueError (a non-finite number) leaves the dict to the sender."""
    hold_full_s: float = 0.0
    """How long the full pass waits after the coarse batch for a newer revision (0: not at all).

    The session sets it for an interactive revision (a drag step): the next one usually arrives
    within milliseconds of the coarse batch, and a full pass started meanwhile is cancelled
    unseen, after its grid build has taken a core from the browser."""
    stop: threading.Event = field(default_factory=threading.Event)
    finished: bool = False
    """True once ``done`` or an error was emitted (the revision was not dropped)."""

    def run(self, emit: Emit) -> None:
        """Do the work, emitting solve, batches and done (or one error)."""
        try:
            self._run(emit)
        except SceneError as exc:
            emit(self.revision, error_message(self.revision, "/scene" + exc.path, exc.message))
            self.finished = True
        except Exception:  # an unexpected failure must not end the session
            logger.exception("session job for revision %d failed", self.revision)
            emit(self.revision, error_message(self.revision, "", INTERNAL_ERROR_MESSAGE))
            self.finished = True

    def _run(self, emit: Emit) -> None:
        scene = parse_scene(self.doc)
        with kernel_threads(KERNEL_THREADS[scene.dim]):
            self._solve_and_trace(scene, emit)

    def _solve_and_trace(self, scene, emit: Emit) -> None:
        stopped = self.stop.is_set
        # an element is refused (at its path) before it expands past the limit
        solution = solve_scene(scene, max_constrained=self.max_particles)
        if stopped():
            return
        particles = solution.to_document()["particles"]
        solved: object = solve_message(self.revision, particles, solution.report())
        if self.encode_solve is not None:
            # on a non-finite number the dict stays: the sender answers it with an error message
            with contextlib.suppress(ValueError):
                solved = self.encode_solve(solved)
        emit(self.revision, solved)
        dim = solution.scene.dim
        counts = {"coarse": 0, "full": 0}
        batches = 0
        for batch in iter_progressive_batches(
            solution,
            self.settings,
            coarse_count=self.coarse_count,
            batch_size=self.batch_size,
            should_stop=stopped,
        ):
            lines = (
                batch.lines[: max(0, self.settings.max_lines - counts["full"])]
                if batch.kind == "full"
                else batch.lines
            )
            if not lines:
                continue
            frame = encode_batch(
                revision=self.revision,
                batch=batches,
                first_line=counts[batch.kind],
                kind=batch.kind,
                dim=dim,
                lines=lines,
            )
            emit(self.revision, frame)
            counts[batch.kind] += len(lines)
            batches += 1
            if batches == 1 and self.flush is not None:
                self.flush()
            if batch.kind == "coarse" and self.hold_full_s > 0 and self.stop.wait(self.hold_full_s):
                return  # superseded while held: the full pass never starts
        if stopped():
            return
        elapsed = 1000.0 * (self.clock() - self.received)
        emit(
            self.revision,
            done_message(
                self.revision,
                lines=counts["full"],
                coarse_lines=counts["coarse"],
                batches=batches,
                elapsed_ms=elapsed,
                dropped=self.dropped(),
            ),
        )
        self.finished = True
