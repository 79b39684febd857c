"""The host-thread helpers (`lepp._accel`): the switch that turns threads off, results, exceptions.

Every expectation here is fixed by the test, not recomputed the way the code
does it: the usable CPUs are set through `os.sched_getaffinity` (or
`os.cpu_count` where that does not exist) and `LEPP_NO_THREADS` through the
environment, whatever the machine has; "in a second thread" means run by
another thread than the caller's, at the same time as the caller's work (a
barrier that only opens when both run at once).
"""

import os
import threading
import time

import pytest

from lepp._accel import THREAD_MIN_WORK, Beside, halves, side_by_side, threads_allowed, threads_pay_off

TIMEOUT = 10.0  # seconds a barrier waits before it counts as "not side by side"


@pytest.fixture(autouse=True)
def _no_switch_from_outside(monkeypatch):
    monkeypatch.delenv("LEPP_NO_THREADS", raising=False)


def cpus(monkeypatch, n: int) -> None:
    """This process may run on `n` CPUs, as `os.sched_getaffinity` reports (the machine may have more)."""
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(n)), raising=False)


def caller() -> int:
    return threading.get_ident()


# -- the switch -----------------------------------------------------------------------------


@pytest.mark.parametrize("n,expected", [(1, False), (2, True), (64, True)])
def test_threads_allowed_follows_the_usable_cpus(monkeypatch, n, expected):
    cpus(monkeypatch, n)
    monkeypatch.setattr(os, "cpu_count", lambda: 64)  # the machine's count does not matter
    assert threads_allowed() is expected


@pytest.mark.parametrize("count,expected", [(None, False), (1, False), (2, True)])
def test_without_an_affinity_the_cpu_count_decides(monkeypatch, count, expected):
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)  # as on macOS and Windows
    monkeypatch.setattr(os, "cpu_count", lambda: count)
    assert threads_allowed() is expected


@pytest.mark.parametrize("value,expected", [(None, True), ("", True), ("0", True), ("1", False), ("yes", False)])
def test_lepp_no_threads_turns_threads_off(monkeypatch, value, expected):
    cpus(monkeypatch, 2)
    if value is not None:
        monkeypatch.setenv("LEPP_NO_THREADS", value)
    assert threads_allowed() is expected


def test_threads_pay_off_from_the_policy_threshold_and_only_where_allowed(monkeypatch):
    monkeypatch.setitem(THREAD_MIN_WORK, "twins", 100)
    cpus(monkeypatch, 2)
    assert [threads_pay_off(w, "twins") for w in (0, 99, 100, 10**9)] == [False, False, True, True]
    cpus(monkeypatch, 1)
    assert not threads_pay_off(10**9, "twins")
    with pytest.raises(KeyError):
        threads_pay_off(10**9, "no such place")


@pytest.fixture
def place(monkeypatch):
    """A place of the policy whose threads pay off from 100 items."""
    monkeypatch.setitem(THREAD_MIN_WORK, "twins", 100)
    return "twins"


@pytest.mark.parametrize("n,work,cpu_count,expected", [
    (1000, None, 2, [(0, 500), (500, 1000)]), (1001, None, 2, [(0, 500), (500, 1001)]),
    (99, None, 2, [(0, 99)]), (1000, None, 1, [(0, 1000)]), (10, 100, 2, [(0, 5), (5, 10)]),
    (1000, 99, 2, [(0, 1000)]),
])
def test_halves_split_only_where_threads_pay_off(monkeypatch, place, n, work, cpu_count, expected):
    cpus(monkeypatch, cpu_count)
    assert [(s.start, s.stop) for s in halves(n, place, work)] == expected


def test_no_threads_switch_gives_one_slice(monkeypatch, place):
    cpus(monkeypatch, 2)
    monkeypatch.setenv("LEPP_NO_THREADS", "1")
    assert [(s.start, s.stop) for s in halves(10**6, place)] == [(0, 10**6)]


# -- side_by_side and Beside ----------------------------------------------------------------


def test_side_by_side_runs_the_others_in_threads_at_the_same_time(monkeypatch):
    cpus(monkeypatch, 2)
    meet = threading.Barrier(3, timeout=TIMEOUT)  # opens only while all three functions run at once

    def fn(k):
        meet.wait()
        return k, caller()

    out = side_by_side([lambda: fn(0), lambda: fn(1), lambda: fn(2)])
    assert [k for k, _ in out] == [0, 1, 2]
    assert out[0][1] == caller()  # the first in the caller
    assert len({out[0][1], out[1][1], out[2][1]}) == 3  # each other one in a thread of its own


def test_side_by_side_of_one_function_runs_it_in_the_caller():
    assert side_by_side([lambda: (7, caller())]) == [(7, caller())]


def test_beside_runs_while_the_caller_goes_on(monkeypatch, place):
    cpus(monkeypatch, 2)
    started, release = threading.Event(), threading.Event()

    def fn():
        started.set()
        assert release.wait(TIMEOUT)
        return caller()

    b = Beside(fn, place, 100)
    assert started.wait(TIMEOUT), "fn did not start before result() was asked for"
    release.set()
    assert b.result() != caller()


@pytest.mark.parametrize("cpu_count,work", [(2, 99), (1, 100)])
def test_unthreaded_work_runs_in_the_caller_only_when_asked_for(monkeypatch, place, cpu_count, work):
    cpus(monkeypatch, cpu_count)
    ran = []
    b = Beside(lambda: ran.append(caller()) or "done", place, work)
    b.wait()  # nothing to wait for: the work has not run
    assert ran == []
    assert b.result() == "done"
    assert ran == [caller()]


@pytest.mark.parametrize("threaded", [False, True])
def test_exceptions_surface_at_result(monkeypatch, place, threaded):
    cpus(monkeypatch, 2)
    where = []

    def boom():
        where.append(caller())
        raise ValueError("from the second thread")

    b = Beside(boom, place, 100 if threaded else 0)
    b.wait()  # waiting does not raise
    with pytest.raises(ValueError, match="second thread"):
        b.result()
    assert (where[0] != caller()) is threaded
    with pytest.raises(ValueError, match="second thread"):
        side_by_side([lambda: 1, boom] if threaded else [boom])


def test_a_failing_first_function_still_waits_for_the_others(monkeypatch):
    cpus(monkeypatch, 2)
    finished = []

    def slow():
        time.sleep(0.2)
        finished.append(True)

    def fail():
        raise RuntimeError("first")

    with pytest.raises(RuntimeError, match="first"):
        side_by_side([fail, slow])
    assert finished == [True]  # not left running against the caller's next work
