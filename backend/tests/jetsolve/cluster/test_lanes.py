"""Lane planning and the cursor that hands out frames, without a cluster."""

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jetsolve.cluster.engine import FrameJob, FrameOutcome
from jetsolve.cluster.lanes import MAX_LANE, LaneCursor, plan_lanes


def _jobs(count):
    return [FrameJob(k, Path(f"in/{k}.npz"), Path(f"out/{k}.jetz")) for k in range(count)]


def _indices(lane):
    return [job.index for job in lane.jobs]


def test_two_workers_work_one_span_from_both_ends():
    lanes, per_lane = plan_lanes(_jobs(24), {}, workers=2)
    assert per_lane == 12
    assert [_indices(lane) for lane in lanes] == [list(range(24)), list(range(23, -1, -1))]


def test_long_sequences_get_a_cold_frame_every_two_lanes_at_most():
    lanes, per_lane = plan_lanes(_jobs(100), {}, workers=2)
    assert per_lane <= MAX_LANE and len(lanes) >= 100 / MAX_LANE
    covered = [i for lane in lanes for i in _indices(lane)]
    assert sorted(set(covered)) == list(range(100))
    assert all(covered.count(i) <= 2 for i in range(100))
    assert all(len(lane.jobs) <= 2 * MAX_LANE for lane in lanes)
    lanes, per_lane = plan_lanes(_jobs(10), {}, workers=1)
    assert per_lane == 10 and [_indices(lane) for lane in lanes] == [list(range(10))]


def test_fixed_chains_go_up_only():
    lanes, per_lane = plan_lanes(_jobs(5), {}, workers=2, chain_length=1)
    assert per_lane == 1 and [_indices(lane) for lane in lanes] == [[0], [1], [2], [3], [4]]
    lanes, _ = plan_lanes(_jobs(6), {}, workers=2, chain_length=3)
    assert [_indices(lane) for lane in lanes] == [[0, 1, 2], [3, 4, 5]]
    with pytest.raises(ValueError, match="--chain must be >= 1"):
        plan_lanes(_jobs(3), {}, workers=1, chain_length=0)


def test_lanes_start_from_the_up_to_date_frames_beside_them():
    done = {k: FrameOutcome(k, f"{k}.npz", f"out/{k}.jetz", "skipped") for k in (0, 1, 2, 5)}
    lanes, _ = plan_lanes(_jobs(8), done, workers=1)
    assert [_indices(lane) for lane in lanes] == [[3, 4], [6, 7]]
    assert lanes[0].previous is done[2] and lanes[1].previous is done[5]
    done = {k: FrameOutcome(k, f"{k}.npz", f"out/{k}.jetz", "skipped") for k in (0, 9)}
    up, down = plan_lanes(_jobs(10), done, workers=2)[0]
    assert _indices(up) == list(range(1, 9)) and _indices(down) == list(range(8, 0, -1))
    assert up.previous is done[0] and down.previous is done[9]


def test_the_cursor_stops_a_lane_at_a_frame_the_other_took():
    cursor = LaneCursor(plan_lanes(_jobs(6), {}, workers=2)[0])
    assert [(lane, job.index) for lane, _, job in cursor.start()] == [(0, 0), (1, 5)]
    assert cursor.after(0, 0).index == 1
    assert cursor.after(1, 0).index == 4
    assert cursor.after(0, 1).index == 2
    assert cursor.after(0, 2).index == 3
    assert cursor.after(1, 1) is None  # frame 3 is taken: the lanes met
    assert cursor.after(0, 3) is None
    assert cursor.taken == set(range(6))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(1, 50), min_size=2, max_size=2 * MAX_LANE))  # past it: more lanes
def test_two_lanes_end_within_one_frame_of_each_other(costs):
    """Two workers, one lane each, frames of any cost: every frame is computed once and the
    workers finish at most one frame's cost apart."""
    cursor = LaneCursor(plan_lanes(_jobs(len(costs)), {}, workers=2)[0])
    clock, position, computed = [0, 0], [0, 0], []
    running = {lane: job for lane, _, job in cursor.start()}
    for lane, job in running.items():
        clock[lane] += costs[job.index]
    while running:
        lane = min(running, key=lambda n: clock[n])  # the worker whose frame finishes first
        computed.append(running.pop(lane).index)
        following = cursor.after(lane, position[lane])
        if following is not None:
            position[lane] += 1
            running[lane] = following
            clock[lane] += costs[following.index]
    assert sorted(computed) == list(range(len(costs)))
    assert abs(clock[0] - clock[1]) <= max(costs)
