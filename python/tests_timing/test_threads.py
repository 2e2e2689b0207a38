"""The GIL is released while the library works, Ctrl-C stops a sweep, and repeated solves do
not grow the process. Wall-clock claims: ctest runs this file alone (RUN_SERIAL), so that no
other test shares the two cores; each timing is the best of three, to keep a stray process from
deciding it."""

import os
import pathlib
import signal
import sys
import threading
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / "tests"))
from conftest import EXAMPLES  # noqa: E402


@pytest.fixture(scope="module")
def vsaopt():
    import vsaopt as module
    return module


@pytest.fixture(scope="module")
def qa(vsaopt):
    # The QA throw by switching-time optimization: collocation's IPOPT solves take turns
    # (MUMPS keeps global state; ipopt_adapter.cpp), so `auto` would not run two at once.
    return vsaopt.Problem.from_file(str(EXAMPLES / "qa_joint.yaml")).with_values(
        {"solver.method": "switching_time"})


def best_of(runs, work):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


@pytest.mark.skipif(os.cpu_count() < 2, reason="two solves at once need two cores")
def test_two_threads_solve_at_once(vsaopt, qa):
    expected = vsaopt.solve(qa).objective

    def two_at_once():
        answers = []
        threads = [threading.Thread(target=lambda: answers.append(vsaopt.solve(qa).objective))
                   for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert answers == [expected, expected]

    one = best_of(3, lambda: vsaopt.solve(qa))
    two = best_of(3, two_at_once)
    print("one solve %.3f s, two in two threads %.3f s (%.2fx)" % (one, two, two / one))
    assert two < 1.5 * one


@pytest.mark.skipif(os.cpu_count() < 2, reason="a parallel sweep needs two cores")
def test_a_sweep_on_two_threads_is_faster(vsaopt, qa):
    grid = {"control.motor_velocity": ["%d deg/s" % v for v in (30, 45, 65, 80)]}
    one = best_of(2, lambda: vsaopt.sweep(qa, grid, threads=1))
    two = best_of(2, lambda: vsaopt.sweep(qa, grid, threads=2))
    print("sweep of 4 points: 1 thread %.3f s, 2 threads %.3f s" % (one, two))
    assert two < 0.8 * one


def interrupted(after_s, work):
    """Runs work() with a SIGINT sent after `after_s` seconds: the KeyboardInterrupt it raised
    and how long after the signal it came [s]."""
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(after_s, interrupt).start()
    with pytest.raises(KeyboardInterrupt) as caught:
        work()
    return caught.value, time.perf_counter() - sent[0]


FORTY_POINTS = {"control.motor_velocity": ["%g deg/s" % (20 + v) for v in range(40)]}


def test_ctrl_c_stops_a_sweep_and_keeps_the_finished_points(vsaopt, qa):
    error, latency = interrupted(2.0, lambda: vsaopt.sweep(qa, FORTY_POINTS, threads=2))
    print("KeyboardInterrupt %.3f s after SIGINT, 2 s into the sweep" % latency)
    assert latency < 0.25  # the issue's ~0.1 s, with room for a loaded machine
    partial = error.partial
    done = len(partial["status"])
    assert 0 < done < 40
    for i in range(done):  # each a finished answer of its point, as a solve alone gives it
        alone = vsaopt.solve(qa.with_values(
            {"control.motor_velocity": partial["control.motor_velocity"][i]}))
        assert partial["status"][i] == alone.status
        assert partial["objective"][i] == alone.objective


def test_ctrl_c_is_not_held_up_by_a_slow_progress_printer(vsaopt, qa):
    _, latency = interrupted(1.5, lambda: vsaopt.sweep(
        qa, FORTY_POINTS, threads=2, progress=lambda done, total: time.sleep(0.2)))
    print("with a 0.2 s progress printer: KeyboardInterrupt %.3f s after SIGINT" % latency)
    assert latency < 0.5  # at most the printer call under way, not one per point left


def test_ctrl_c_stops_a_reproduction_at_its_next_step(vsaopt, tmp_path):
    _, latency = interrupted(
        1.0, lambda: vsaopt.reproduce(str(tmp_path / "paper"), progress=None))
    print("reproduce: KeyboardInterrupt %.3f s after SIGINT" % latency)
    # It stops at its next step: the signal comes during the longest, Fig. 6's 20 collocation
    # solves (11.6 s here, ~2x that on a slower machine), which have no cancel points.
    assert latency < 40.0
    assert not (tmp_path / "paper").exists()  # nothing written


def test_ctrl_c_stops_a_solve(vsaopt):
    # The arm example runs for minutes; Ctrl-C ends it at once.
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "two_link_throw.yaml"))
    _, latency = interrupted(1.0, lambda: vsaopt.solve(problem))
    print("KeyboardInterrupt %.3f s after SIGINT" % latency)
    assert latency < 0.5


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_leak_over_ten_thousand_solves(vsaopt):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml"))
    for _ in range(1000):  # allocator pools and caches settle
        vsaopt.solve(problem)
    before = rss_bytes()
    for _ in range(10000):
        solution = vsaopt.solve(problem)
        assert solution.status == "optimal"
    after = rss_bytes()
    print("RSS %.1f MB before, %.1f MB after 10 000 solves" % (before / 1e6, after / 1e6))
    assert abs(after - before) <= 0.05 * before
