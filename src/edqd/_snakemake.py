"""A workaround for Snakemake's scheduler, applied by the Snakefile (workflow/rules/common.smk).

Why: with a job rate limit, which Snakemake always has (``--max-jobs-per-timespan``, default ``100/1s``, and the
command line cannot turn it off), every pass of the scheduler's loop ends by starting a timer that wakes the loop
again after the timespan (``JobScheduler._schedule_reevalutation``, Snakemake 9.27). A pass woken by that timer
starts the next one, and a pass woken by a finished job starts one more: after N finished jobs, N timers each wake
the loop once a second, and every pass reads the size of every ready job's inputs. On this project's 2-core VM the
Snakemake process itself used 0.11 of a core after 4 battery jobs, 0.46 after 18 and 0.74 after 26, taken from the
jobs it runs (upstream: snakemake/snakemake pull request 3744, open). Here one pending timer serves every pass:
the loop still wakes once per timespan, so a job held back by the rate limit still starts, and the jobs,
their order and the results are Snakemake's. ``benchmarks/scheduler.py`` measures the difference.

A second one for its benchmark files: Snakemake samples a benchmarked job every 0.5 s for its first 15 s, then
every 30 s, and takes no sample when the job ends, so ``cpu_time`` and ``mean_load`` miss up to the last 30 s of a
job (upstream: snakemake/snakemake issue 851). The record's 130 s runs showed about 100 s of CPU, and every 27 s
robustness job just under 15 s. Here every job is sampled every 2 s for its whole life (``benchmark_interval``),
so a file misses at most the job's last 2 s; ``benchmarks/job_benchmarks.py`` measures both.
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


BENCHMARK_INTERVAL_S = 2.0  # a sample reads /proc/<pid>/smaps: 9 ms for a 290 MB robustness job, 0.45 % of a core


def benchmark_interval(seconds: float = BENCHMARK_INTERVAL_S, benchmarked: Any = None) -> bool:
    """Make Snakemake's ``benchmarked`` sample a job every ``seconds`` for its whole life, not every 30 s after 15 s.

    ``cpu_time`` and ``mean_load`` in a benchmark file then miss at most the job's last ``seconds``. Returns True when
    it changed the default now, False when it was that already. Raises ValueError for ``seconds`` <= 0 and
    RuntimeError when ``benchmarked`` has no ``interval`` parameter (a Snakemake whose benchmark changed).
    """
    import inspect

    if not seconds > 0:
        raise ValueError(f"seconds: got {seconds!r}, allowed: > 0")
    if benchmarked is None:
        from snakemake import benchmark

        benchmarked = benchmark.benchmarked
    fn = getattr(benchmarked, "__wrapped__", benchmarked)  # @contextmanager keeps the generator function there
    params = list(inspect.signature(fn).parameters.values())
    if not params or params[-1].name != "interval" or params[-1].default is inspect.Parameter.empty:
        raise RuntimeError(f"{fn.__module__}.{fn.__name__}{inspect.signature(fn)}: expected a last parameter "
                           "'interval' with a default; review edqd._snakemake for this Snakemake version")
    if fn.__defaults__[-1] == seconds:
        return False
    fn.__defaults__ = (*fn.__defaults__[:-1], float(seconds))
    return True
