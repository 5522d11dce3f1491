"""edqd._snakemake: Snakemake's scheduler keeps one pending re-evaluation timer instead of one per finished job."""

from __future__ import annotations

import threading
import time

import pytest

from edqd._snakemake import one_reevaluation_timer


class _Scheduler:
    """The part of Snakemake's JobScheduler the workaround touches, with Snakemake 9.27's timer per call."""

    def __init__(self) -> None:
        self._open_jobs = threading.Semaphore(0)

    def _schedule_reevalutation(self, delay: float) -> None:
        threading.Timer(delay, lambda: self._open_jobs.release()).start()


def _wakeups(scheduler: _Scheduler) -> int:
    n = 0
    while scheduler._open_jobs.acquire(blocking=False):
        n += 1
    return n


def _patched_class() -> type[_Scheduler]:
    cls = type("Scheduler", (_Scheduler,), {})
    assert one_reevaluation_timer(cls) is True
    return cls


def test_unpatched_scheduler_wakes_once_per_call() -> None:
    """The bug the workaround is for: every call adds a timer, so 20 passes give 20 wake-ups."""
    s = _Scheduler()
    for _ in range(20):
        s._schedule_reevalutation(0.05)
    time.sleep(0.4)
    assert _wakeups(s) == 20


def test_many_calls_give_one_wakeup() -> None:
    s = _patched_class()()
    for _ in range(20):
        s._schedule_reevalutation(0.05)
    time.sleep(0.4)
    assert _wakeups(s) == 1


def test_a_pass_woken_by_the_timer_starts_the_next_one() -> None:
    """The loop still wakes once per timespan: a job held back by the rate limit is not stranded."""
    s = _patched_class()()
    for _ in range(3):
        s._schedule_reevalutation(0.02)
        assert s._open_jobs.acquire(timeout=2.0)  # the timer woke the loop; the pass schedules the next
    s._schedule_reevalutation(0.02)
    time.sleep(0.3)
    assert _wakeups(s) == 1


def test_schedulers_do_not_share_their_timer() -> None:
    cls = _patched_class()
    a, b = cls(), cls()
    a._schedule_reevalutation(0.05)
    b._schedule_reevalutation(0.05)
    time.sleep(0.4)
    assert (_wakeups(a), _wakeups(b)) == (1, 1)


def test_patching_twice_is_a_no_op() -> None:
    cls = _patched_class()
    method = cls._schedule_reevalutation
    assert one_reevaluation_timer(cls) is False
    assert cls._schedule_reevalutation is method


def test_a_scheduler_without_the_method_is_refused() -> None:
    with pytest.raises(RuntimeError, match="_schedule_reevalutation"):
        one_reevaluation_timer(type("Other", (), {}))


def test_snakemakes_scheduler_has_the_method_it_patches() -> None:
    """A Snakemake upgrade that renames or drops the method fails here, so the workaround gets reviewed."""
    from snakemake.scheduling.job_scheduler import JobScheduler

    cls = type("JobSchedulerCopy", (JobScheduler,), {})
    assert one_reevaluation_timer(cls) is True
    assert getattr(cls._schedule_reevalutation, "_edqd_one_reevaluation_timer", False)


def test_the_workaround_is_applied_only_to_the_snakemake_it_was_written_for() -> None:
    """Another Snakemake's scheduler may differ in ways the method's name does not show: leave it alone."""
    import snakemake

    from edqd._snakemake import WRITTEN_FOR

    assert snakemake.__version__ == WRITTEN_FOR  # environment.lock's: update both, after reviewing the workaround
    cls = type("Scheduler", (_Scheduler,), {})
    method = cls._schedule_reevalutation
    with pytest.warns(UserWarning, match=r"Snakemake 9\.99\.0 is not 9\.27\.1.*not applied"):
        assert one_reevaluation_timer(cls, version="9.99.0") is False
    assert cls._schedule_reevalutation is method
    assert one_reevaluation_timer(cls, version=WRITTEN_FOR) is True
