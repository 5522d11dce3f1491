"""`edqd progress`: Snakemake's log and the jobs' own logs read back into jobs done, running and time left."""

from __future__ import annotations

from datetime import datetime

from edqd import cli
from edqd.progress import generation_progress, latest_log, parse_log, report

LOG = """Building DAG of jobs...
Provided cores: 2
Job stats:
job           count
----------  -------
battery_run       2
simulate          4
all               1
paper             1
total             8

Select jobs to execute...
[Thu Dec 17 10:00:00 2026]
Job 3: simulate: EDQD-M3 seed 0 (progress: logs/simulate/EDQD-M3/0.log)
[Thu Dec 17 10:00:00 2026]
Job 4: simulate: EDQD-M3 seed 1 (progress: logs/simulate/EDQD-M3/1.log)
[Thu Dec 17 10:01:00 2026]
Finished jobid: 3 (Rule: simulate)
1 of 8 steps (12%) done
[Thu Dec 17 10:01:00 2026]
localrule simulate:
    output: results/runs/EDQD-M3/2/run.npz
    log: logs/simulate/EDQD-M3/2.log
    jobid: 5
[Thu Dec 17 10:01:20 2026]
Finished jobid: 4 (Rule: simulate)
2 of 8 steps (25%) done
"""


def test_parse_log_counts_jobs_per_rule_and_their_times():
    p = parse_log(LOG)
    assert p.planned == {"battery_run": 2, "simulate": 4}
    assert p.cores == 2
    assert p.done("simulate") == 2
    assert [j.log for j in p.running()] == ["logs/simulate/EDQD-M3/2.log"]  # from the rule block
    assert sorted(j.seconds for j in p.jobs.values() if j.seconds is not None) == [60.0, 80.0]


def test_report_shows_the_running_run_and_estimates_the_time_left(tmp_path):
    log = tmp_path / "logs/simulate/EDQD-M3/2.log"
    log.parent.mkdir(parents=True)
    log.write_text("... INFO edqd.run: 100/1000 generations run; generation 99: active 200, n_occ 50, mean fitness"
                   " 3.10; elapsed 5.0s, eta 45.0s\n")
    text = report(parse_log(LOG), tmp_path, now=datetime(2026, 12, 17, 10, 1, 30))
    lines = text.splitlines()
    assert lines[0] == "2 of 6 jobs done, 1 running (2 cores)"
    assert "simulate: 2/4 done, 1 running, 1 waiting (median 70 s a job)" in lines[1]
    assert "logs/simulate/EDQD-M3/2.log: 100/1000 generations, eta 45 s, started 30 s ago" in lines[2]
    assert "not started: battery_run 2" in text
    # one waiting run at the median 70 s over 2 cores, plus the running run's 45 s
    assert lines[-1] == "time left: about 80 s, plus battery_run (not timed yet)"


def test_generation_progress_of_a_battery_log_extrapolates_its_eta(tmp_path):
    log = tmp_path / "r.log"
    log.write_text("x INFO edqd.battery: adaptation 50/200: generation 1050 mean fitness 1.4, active 200, "
                   "n_occ 13; elapsed 10.0s\n")
    assert generation_progress(log) == (50, 200, 30.0)
    assert generation_progress(tmp_path / "missing.log") is None


def test_latest_log_skips_reports_and_dry_runs(tmp_path):
    d = tmp_path / ".snakemake/log"
    d.mkdir(parents=True)
    (d / "2026-12-17T100000.000000.snakemake.log").write_text(LOG)
    (d / "2026-12-17T110000.000000.snakemake.log").write_text(LOG + "This was a dry-run (flag -n).\n")
    (d / "2026-12-17T120000.000000.snakemake.log").write_text("Report created.\n")
    assert latest_log(tmp_path).name.startswith("2026-12-17T100000")
    assert latest_log(tmp_path / "nowhere") is None


def test_cli_progress_prints_the_report_and_names_a_directory_without_a_run(tmp_path, capsys):
    (tmp_path / ".snakemake/log").mkdir(parents=True)
    (tmp_path / ".snakemake/log/2026-12-17T100000.000000.snakemake.log").write_text(LOG)
    assert cli.main(["progress", "--dir", str(tmp_path)]) == 0
    assert capsys.readouterr().out.startswith("2 of 6 jobs done")
    assert cli.main(["progress", "--dir", str(tmp_path / "empty")]) == 2
    assert "has no Snakemake log" in capsys.readouterr().err


def test_a_job_known_only_by_its_end_still_counts():
    p = parse_log(LOG + "[Thu Dec 17 10:02:00 2026]\nFinished jobid: 9 (Rule: battery_run)\n")
    assert p.done("battery_run") == 1
    assert p.jobs[9].seconds is None  # its start is not in the log
