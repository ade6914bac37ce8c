"""side_process: a call in a spawned process; its value, its error, its death and its cancel
reach the caller."""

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


def work_until_stopped(*, should_stop, progress):
    progress(0.5)
    while not should_stop():
        pass
    raise Cancelled("stopped")


def test_the_value_and_the_progress_come_back():
    seen = []
    assert SideProcess(add, (2, 3)).result(progress=seen.append) == 5
    assert all(0.0 <= f <= 1.0 for f in seen)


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


def test_this_process_may_spawn():
    assert can_spawn()
