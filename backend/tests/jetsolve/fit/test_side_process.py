"""side_process: a call in a spawned process; its value, its error, its death and its cancel
reach the caller."""

import multiprocessing
import os

import pytest

from jetsolve.errors import Cancelled
from jetsolve.fit.side_process import SideProcess, SideProcessLost, can_spawn


# the spawned process imports these by module and name, so they live at module level
def add(a, b, *, should_stop, progress):
    progress(1.0)
    return a + b


def refuse(name, *, should_stop, progress):
    raise ValueError(f"{name} is not a field")


def die(code, *, should_stop, progress):
    os._exit(code)


def report_can_spawn(queue):
    queue.put(can_spawn())


def work_until_stopped(*, should_stop, progress):
    progress(0.5)
    while not should_stop():
        pass
    raise Cancelled("stopped")


def test_the_value_and_the_progress_come_back():
    seen = []
    side = SideProcess(add, (2, 3))
    assert side.result(progress=seen.append) == 5
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert side.fraction == 1.0  # the call's last progress, set before it sent its value


def test_the_call_s_error_is_raised_in_the_caller_with_its_message():
    with pytest.raises(ValueError, match="plume.npz is not a field"):
        SideProcess(refuse, ("plume.npz",)).result()


def test_a_process_that_dies_says_so_with_its_exit_code():
    with pytest.raises(SideProcessLost, match="exit code 3"):
        SideProcess(die, (3,)).result()


def test_the_caller_s_cancel_stops_the_process():
    side = SideProcess(work_until_stopped, ())
    with pytest.raises(Cancelled):
        side.result(should_stop=lambda: side.fraction >= 0.5)
    assert not side.alive


def test_this_process_may_spawn_and_a_daemonic_one_may_not():
    assert can_spawn()
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    daemon = ctx.Process(target=report_can_spawn, args=(queue,), daemon=True)
    daemon.start()
    assert queue.get(timeout=60) is False  # a Dask worker's process: the sweeps stay in it
    daemon.join()
