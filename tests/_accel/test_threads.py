"""The host-thread helpers (`lepp._accel._threads`): results, exceptions, and the switch that turns threads off."""

import threading

import pytest

from lepp._accel._threads import Beside, side_by_side, threads_allowed


def test_side_by_side_returns_results_in_order_and_uses_a_second_thread(monkeypatch):
    monkeypatch.delenv("LEPP_NO_THREADS", raising=False)
    if not threads_allowed():
        pytest.skip("one usable CPU: no second thread by design")
    names = side_by_side([lambda: threading.current_thread().name, lambda: threading.current_thread().name], True)
    assert names[0] == threading.current_thread().name and names[1] != names[0]
    assert side_by_side([lambda: 1, lambda: 2, lambda: 3], True) == [1, 2, 3]
    assert side_by_side([lambda: 1, lambda: 2], False) == [1, 2]


@pytest.mark.parametrize("threaded", [False, True])
def test_exceptions_surface_at_result(threaded):
    def boom():
        raise ValueError("from the second thread")

    b = Beside(boom, threaded)
    with pytest.raises(ValueError, match="second thread"):
        b.result()
    with pytest.raises(ValueError, match="second thread"):
        side_by_side([lambda: 1, boom], threaded)


def test_unthreaded_work_runs_only_when_asked_for():
    ran = []
    b = Beside(lambda: ran.append(1), threaded=False)
    b.wait()
    assert ran == []
    b.result()
    assert ran == [1]


def test_lepp_no_threads_turns_threads_off(monkeypatch):
    monkeypatch.setenv("LEPP_NO_THREADS", "1")
    assert not threads_allowed()
    names = side_by_side([lambda: threading.current_thread().name, lambda: threading.current_thread().name], True)
    assert names[0] == names[1] == threading.current_thread().name
    monkeypatch.setenv("LEPP_NO_THREADS", "0")
    assert threads_allowed() == (len(__import__("os").sched_getaffinity(0)) > 1)
