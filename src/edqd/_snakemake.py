"""A workaround for Snakemake's scheduler, applied by the Snakefile (workflow/rules/common.smk).

Why: with a job rate limit, which Snakemake always has (``--max-jobs-per-timespan``, default ``100/1s``, and the
command line cannot turn it off), every pass of the scheduler's loop ends by starting a timer that wakes the loop
again after the timespan (``JobScheduler._schedule_reevalutation``, Snakemake 9.27). A pass woken by that timer
starts the next one, and a pass woken by a finished job starts one more: after N finished jobs, N timers each wake
the loop once a second, and every pass reads the size of every ready job's inputs. On this project's 2-core VM the
Snakemake process itself used 0.11 of a core after 4 battery jobs, 0.46 after 18 and 0.74 after 26, taken from the
jobs it runs (upstream: snakemake/snakemake pull request 3744, open). Here one pending timer serves every pass:
the loop still wakes once per timespan, so a job held back by the rate limit still starts, and the jobs,
their order and the results are Snakemake's. ``benchmarks/scheduler.py`` measured the difference (removed; in git at
``18e6e9d``).

It is applied only to the Snakemake it was written for (WRITTEN_FOR, environment.lock's). Snakemake's benchmark
files are left as Snakemake writes them (their ``cpu_time`` misses up to a job's last 30 s: upstream issue 851);
each job reports its own CPU time and peak memory at the end of its log instead (edqd._usage).
"""

from __future__ import annotations

import threading
from typing import Any

_MARK = "_edqd_one_reevaluation_timer"
WRITTEN_FOR = "9.27.1"
"""The Snakemake (environment.lock's) whose scheduler ``one_reevaluation_timer`` was written for and tested on."""


def one_reevaluation_timer(scheduler_cls: type | None = None, version: str | None = None) -> bool:
    """Make ``scheduler_cls`` (Snakemake's JobScheduler) keep at most one pending re-evaluation timer.

    Returns True when it patched the class now, False when it was patched already or when the Snakemake running
    is not the one the workaround was written for (``version``, default ``snakemake.__version__``, is not
    WRITTEN_FOR: Snakemake's own scheduler then runs, with a warning). Raises RuntimeError when the class has no
    ``_schedule_reevalutation`` (the workaround must be reviewed, not silently skipped).
    """
    if scheduler_cls is None:
        import snakemake
        from snakemake.scheduling.job_scheduler import JobScheduler

        scheduler_cls = JobScheduler
        version = snakemake.__version__ if version is None else version
    if version is not None and version != WRITTEN_FOR:
        import warnings

        warnings.warn(f"edqd: Snakemake {version} is not {WRITTEN_FOR}, for which edqd._snakemake's scheduler "
                      "workaround was written: not applied (the workflow runs the same; Snakemake itself may use "
                      "more CPU)", stacklevel=2)
        return False
    original = getattr(scheduler_cls, "_schedule_reevalutation", None)
    if original is None:
        raise RuntimeError(f"{scheduler_cls.__module__}.{scheduler_cls.__name__} has no _schedule_reevalutation: "
                           "review edqd._snakemake for this Snakemake version")
    if getattr(original, _MARK, False):
        return False
    lock = threading.Lock()

    def schedule_reevaluation(self: Any, delay: float) -> None:
        # The pending flag is cleared before the release, so a pass woken by this timer starts the next one.
        with lock:
            if getattr(self, "_edqd_timer_pending", False):
                return
            self._edqd_timer_pending = True

        def wake() -> None:
            with lock:
                self._edqd_timer_pending = False
            self._open_jobs.release()

        timer = threading.Timer(delay, wake)
        timer.daemon = True  # nothing is left to wake when Snakemake exits
        timer.start()

    setattr(schedule_reevaluation, _MARK, True)
    schedule_reevaluation.__doc__ = "At most one pending re-evaluation timer (edqd._snakemake)."
    scheduler_cls._schedule_reevalutation = schedule_reevaluation
    return True
