"""edqd._usage: a job's own CPU time and peak memory, written as a log line and read back."""

from __future__ import annotations

import time

from edqd._usage import parse_usage, usage, usage_line


def test_usage_counts_the_cpu_this_process_spends():
    before = usage()
    t = time.process_time()
    while time.process_time() - t < 0.3:  # burn 0.3 s of CPU
        pass
    after = usage()
    assert after["cpu_s"] - before["cpu_s"] >= 0.25
    assert after["max_rss_mib"] >= before["max_rss_mib"] > 10
    assert after["wall_s"] >= before["wall_s"]


def test_the_line_reads_back_and_the_last_one_wins():
    u = {"cpu_s": 12.5, "user_s": 12.25, "sys_s": 0.25, "max_rss_mib": 230.4, "wall_s": 13.0}
    line = usage_line(u)
    assert line == "usage: cpu 12.50 s (user 12.25 s, sys 0.25 s), peak RSS 230.4 MiB, wall 13.00 s"
    log = f"2026-12-24 INFO edqd.run: done\n{usage_line({**u, 'cpu_s': 1.0})}\nmore\n{line}\n"
    assert parse_usage(log) == u
    assert parse_usage("a log of an older edqd\n") is None
