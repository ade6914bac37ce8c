"""Which frames of a sequence each runner computes in turn, and where it starts.

A lane is a list of frames that one runner computes one after the other, each starting from the
output of the frame the runner computed just before (a warm start: ``FrameTask.load``). By
default the pending frames are cut into spans and every span is worked from both ends at once:
one lane goes up from its first frame, the other down from its last, and a lane stops where its
next frame is already taken by the other. The two meet wherever the frames' costs put them, so a
span whose frames are dearer on one side is still shared evenly between two workers, and a span
costs two cold frames (where a ratio fit chooses the lattice, order and sigma) however the work
falls. With ``chain_length`` the spans are fixed chains that go up only (1: every frame cold).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["MAX_LANE", "Lane", "LaneCursor", "plan_lanes"]

#: Frames a lane is planned to cover at most (its span may be twice that, shared with the lane
#: coming the other way): a cold frame, whose ratio fit chooses lattice, order and sigma anew,
#: comes at least every 2 x MAX_LANE frames; longer lanes would gain little, since only a lane's
#: first frame starts cold.
MAX_LANE = 16


@dataclass(frozen=True)
class Lane:
    """Frames in the order a runner computes them; ``previous``: the up-to-date outcome next to
    the first frame (its warm start), or None."""

    jobs: tuple
    previous: object | None = None


def _runs(pending: Sequence) -> list[list]:
    """The pending jobs in runs of consecutive frames (up-to-date frames cut them)."""
    runs, run = [], []
    for job in pending:
        if run and job.index != run[-1].index + 1:
            runs.append(run)
            run = []
        run.append(job)
    runs.append(run)
    return runs


def plan_lanes(
    jobs: Sequence, done: dict, workers: int, chain_length: int | None = None
) -> tuple[list[Lane], int]:
    """Lanes over the jobs not in ``done`` (index -> up-to-date outcome), and the frames a lane
    is planned to cover.

    By default at least one lane a worker and at most ``MAX_LANE`` frames a lane on average:
    spans of two lanes' frames, each worked from both ends (a run's remainder of one lane's
    frames or fewer gets one lane). A lane whose first frame is next to an up-to-date one starts
    from it.
    """
    pending = [job for job in jobs if job.index not in done]
    if not pending:
        return [], 0
    if chain_length is not None and chain_length < 1:
        raise ValueError(f"--chain must be >= 1, got {chain_length}")
    if chain_length is None:
        lanes_wanted = max(1, workers, math.ceil(len(pending) / MAX_LANE))
        per_lane = math.ceil(len(pending) / lanes_wanted)
        span = 2 * per_lane
    else:
        per_lane = span = chain_length
    lanes = []
    for run in _runs(pending):
        for start in range(0, len(run), span):
            piece = tuple(run[start : start + span])
            lanes.append(Lane(piece, done.get(piece[0].index - 1)))
            if len(piece) > per_lane:  # worth a second cold frame: work it from its end too
                lanes.append(Lane(piece[::-1], done.get(piece[-1].index + 1)))
    return lanes, per_lane


class LaneCursor:
    """Hands out each lane's frames one at a time, none twice: ``start()`` gives the lanes'
    first frames, ``after(lane, position)`` the frame that lane computes next (None where the
    next frame is taken or the lane ends)."""

    def __init__(self, lanes: Sequence[Lane]):
        self.lanes = list(lanes)
        self.taken: set = set()

    def _take(self, lane: int, position: int):
        jobs = self.lanes[lane].jobs
        if position >= len(jobs) or jobs[position].index in self.taken:
            return None
        self.taken.add(jobs[position].index)
        return jobs[position]

    def start(self) -> list[tuple[int, int, object]]:
        """(lane, position 0, job) for every lane whose first frame is not already taken."""
        firsts = ((n, self._take(n, 0)) for n in range(len(self.lanes)))
        return [(n, 0, job) for n, job in firsts if job is not None]

    def after(self, lane: int, position: int):
        """The job at ``position + 1`` of ``lane`` if no lane has taken it yet, else None."""
        return self._take(lane, position + 1)
