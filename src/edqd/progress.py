"""Where a workflow run stands: ``edqd progress`` reads Snakemake's log of the latest run and the jobs' own logs.

Snakemake's terminal says which job starts and how many steps are done; a run of the paper takes an hour, and
a person wants to know which runs are going, how far each is and roughly how long is left. Snakemake's log
(``.snakemake/log/*.snakemake.log``) holds the job counts per rule, each job's start (with its message, which
names its log) and each job's end; a simulation's own log has a progress line every ``run.log_every``
generations ("120/1000 generations run ... eta 48.3s"). From these: per rule, the jobs done, running and
waiting, the generation and ETA of each running simulation, and an estimate of the time left (each rule's
waiting and running jobs at the median time of its finished ones, spread over the cores, plus the longest
ETA of the running ones).
"""

from __future__ import annotations

import re
import statistics
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

TARGETS = ("all", "paper", "ablation")
"""The Snakefile's target rules: they only gather inputs, so they are not counted as jobs."""

_STATS = re.compile(r"^Job stats:\njob\s+count\n[- ]+\n(.*?)\ntotal\s+\d+", re.M | re.S)
_CORES = re.compile(r"^Provided cores: (\d+)", re.M)
_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
_START = re.compile(r"^Job (\d+): (\w+): (.*)$")
_RULE = re.compile(r"^(?:local)?rule (\w+):$")
_JOBID = re.compile(r"^\s+jobid: (\d+)$")
_LOG = re.compile(r"^\s+log: (\S+)")
_DONE = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$")
_GENERATIONS = re.compile(r"(?:(\d+)/(\d+) generations run|adaptation (\d+)/(\d+):)(?:.*?elapsed ([\d.]+)s)?"
                          r"(?:.*?eta ([\d.]+)s)?")
_LOG_IN_MESSAGE = re.compile(r"\((?:progress|log): (\S+)\)")


@dataclass
class Job:
    """One job of the run: its rule, its log (from the message or the rule block), start and end times."""

    rule: str
    start: datetime | None = None
    end: datetime | None = None
    log: str | None = None

    @property
    def seconds(self) -> float | None:
        """How long the job ran; None while it runs or if its start was not seen."""
        return (self.end - self.start).total_seconds() if self.start and self.end else None


@dataclass
class Progress:
    """What one Snakemake log says: the planned jobs per rule, the cores, and every job that started."""

    planned: dict[str, int]
    cores: int
    jobs: dict[int, Job] = field(default_factory=dict)
    log: Path | None = None

    def done(self, rule: str) -> int:
        """How many of ``rule``'s jobs have finished."""
        return sum(1 for j in self.jobs.values() if j.rule == rule and j.end is not None)

    def running(self, rule: str | None = None) -> list[Job]:
        """The jobs started and not finished, of ``rule`` or of every rule."""
        return [j for j in self.jobs.values() if j.end is None and (rule is None or j.rule == rule)]


def parse_log(text: str) -> Progress:
    """The progress recorded in the text of one ``.snakemake/log/*.snakemake.log`` (so far)."""
    m = _STATS.search(text)
    planned = {}
    if m:
        planned = {name: int(n) for name, n in (line.split() for line in m.group(1).strip().splitlines())}
    for target in TARGETS:  # the Snakefile's target rules do no work
        planned.pop(target, None)
    cores = int(c.group(1)) if (c := _CORES.search(text)) else 1
    p = Progress(planned=planned, cores=cores)
    stamp: datetime | None = None
    pending: Job | None = None  # a rule block whose jobid line has not come yet
    for line in text.splitlines():
        if s := _STAMP.match(line):
            stamp = datetime.strptime(" ".join(s.group(1).split()), "%a %b %d %H:%M:%S %Y")
        elif s := _START.match(line):
            logm = _LOG_IN_MESSAGE.search(s.group(3))
            p.jobs[int(s.group(1))] = Job(s.group(2), start=stamp, log=logm.group(1) if logm else None)
        elif s := _RULE.match(line):
            pending = Job(s.group(1), start=stamp)
        elif pending is not None and (s := _LOG.match(line)):
            pending.log = s.group(1).rstrip(",")
        elif pending is not None and (s := _JOBID.match(line)):
            p.jobs[int(s.group(1))] = pending
            pending = None
        elif s := _DONE.match(line):
            job = p.jobs.setdefault(int(s.group(1)), Job(s.group(2)))
            job.end = stamp
    return p


def latest_log(workdir: Path | str = ".") -> Path | None:
    """The newest Snakemake log in ``workdir`` of a run that executes jobs (not a report or a dry run), or None."""
    for log in sorted((Path(workdir) / ".snakemake" / "log").glob("*.snakemake.log"), reverse=True):
        text = log.read_text(errors="replace")
        if "Job stats:" in text and "This was a dry-run" not in text:
            return log
    return None


def generation_progress(log: Path) -> tuple[int, int, float] | None:
    """(generations run, generations, ETA in seconds) from a simulation's or battery job's own log.

    The simulation logs "120/1000 generations run; ... elapsed 20.1s, eta 48.3s"; a battery job
    "adaptation 12/200: ...; elapsed 3.1s" (its ETA is extrapolated from the time so far).
    """
    try:
        lines = log.read_text(errors="replace").splitlines()
    except OSError:
        return None
    for line in reversed(lines):
        if m := _GENERATIONS.search(line):
            k, n = (int(m.group(1)), int(m.group(2))) if m.group(1) else (int(m.group(3)), int(m.group(4)))
            if m.group(6) is not None:
                eta = float(m.group(6))
            elif m.group(5) is not None and k > 0:
                eta = float(m.group(5)) * (n - k) / k  # a battery log says the time so far, not the ETA
            else:
                eta = 0.0
            return k, n, eta
    return None


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds >= 90 else f"{seconds:.0f} s"


def report(p: Progress, workdir: Path | str = ".", now: datetime | None = None) -> str:
    """A few lines for a person: per rule done / running / waiting, the running simulations, the time left."""
    workdir = Path(workdir)
    now = now or datetime.now()
    total = sum(p.planned.values())
    finished = sum(p.done(r) for r in p.planned)
    out = [f"{finished} of {total} jobs done, {len(p.running())} running ({p.cores} cores)"
           + (f"; log: {p.log}" if p.log else "")]
    left = 0.0
    unknown = []
    longest_eta = 0.0
    untouched = []
    for rule, n in p.planned.items():
        done, running = p.done(rule), p.running(rule)
        waiting = n - done - len(running)
        if done == n:
            continue
        if done == 0 and not running:
            untouched.append(f"{rule} {n}")
            unknown.append(rule)
            continue
        times = [j.seconds for j in p.jobs.values() if j.rule == rule and j.seconds is not None]
        median = statistics.median(times) if times else None
        out.append(f"  {rule}: {done}/{n} done, {len(running)} running, {waiting} waiting"
                   + (f" (median {_minutes(median)} a job)" if median is not None else ""))
        for job in running:
            g = generation_progress(workdir / job.log) if job.log else None
            since = f", started {_minutes((now - job.start).total_seconds())} ago" if job.start else ""
            what = job.log or rule
            if g:
                out.append(f"    {what}: {g[0]}/{g[1]} generations, eta {_minutes(g[2])}{since}")
                longest_eta = max(longest_eta, g[2])
            else:
                out.append(f"    {what}{since}")
        if median is not None:
            left += waiting * median
        elif waiting:
            unknown.append(rule)
    if untouched:
        out.append(f"  not started: {', '.join(untouched)}")
    if total and finished < total:
        estimate = left / max(p.cores, 1) + longest_eta
        out.append(f"time left: about {_minutes(estimate)}"
                   + (f", plus {', '.join(unknown)} (not timed yet)" if unknown else ""))
    return "\n".join(out)


__all__ = ["Job", "Progress", "generation_progress", "latest_log", "parse_log", "report"]
