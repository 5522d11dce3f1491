"""What a job cost, said by the job itself: CPU time, peak memory and wall time, as the last line of its log.

Snakemake's benchmark files sample a job every 0.5 s for its first 15 s, then every 30 s, and take no sample when
it ends, so their ``cpu_time`` misses up to the last 30 s of a job (upstream: snakemake/snakemake issue 851). The
process knows its own totals exactly (``getrusage``): every ``edqd`` command ends its log with them, and
``scripts/reproduction_record.py`` reads them from there, so no library's defaults need patching.
"""

from __future__ import annotations

import re
import resource
import time

_STARTED = time.monotonic()
PREFIX = "usage:"
_LINE = re.compile(r"usage: cpu (?P<cpu>[\d.]+) s \(user (?P<user>[\d.]+) s, sys (?P<sys>[\d.]+) s\), "
                   r"peak RSS (?P<rss>[\d.]+) MiB, wall (?P<wall>[\d.]+) s")


def usage() -> dict[str, float]:
    """CPU seconds (user, sys; this process and the children it waited for), peak RSS in MiB, wall seconds."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    user, sys_ = me.ru_utime + kids.ru_utime, me.ru_stime + kids.ru_stime
    return {"cpu_s": user + sys_, "user_s": user, "sys_s": sys_,
            "max_rss_mib": max(me.ru_maxrss, kids.ru_maxrss) / 1024,  # KiB on Linux
            "wall_s": time.monotonic() - _STARTED}


def usage_line(u: dict[str, float] | None = None) -> str:
    """The line a job ends its log with (``parse_usage`` reads it back)."""
    u = usage() if u is None else u
    return (f"{PREFIX} cpu {u['cpu_s']:.2f} s (user {u['user_s']:.2f} s, sys {u['sys_s']:.2f} s), peak RSS "
            f"{u['max_rss_mib']:.1f} MiB, wall {u['wall_s']:.2f} s")


def parse_usage(text: str) -> dict[str, float] | None:
    """The last usage line in a job's log, or None (a log of an older edqd, or of a job that was killed)."""
    found = list(_LINE.finditer(text))
    if not found:
        return None
    m = found[-1]
    return {"cpu_s": float(m["cpu"]), "user_s": float(m["user"]), "sys_s": float(m["sys"]),
            "max_rss_mib": float(m["rss"]), "wall_s": float(m["wall"])}
