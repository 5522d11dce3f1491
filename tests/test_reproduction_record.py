"""scripts/reproduction_record.py, the record's generator: its job-time table on hand-made benchmark files.

The whole script on a finished smoke run with its battery: tests/workflow/test_workflow.py."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _script():
    spec = importlib.util.spec_from_file_location("reproduction_record", ROOT / "scripts/reproduction_record.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _job(root: Path, rel: str, wall: float, cpu: float, rss: float, log: str | None = None) -> None:
    f = root / "benchmarks" / f"{rel}.tsv"
    f.parent.mkdir(parents=True, exist_ok=True)
    f.write_text(HEADER + f"{wall}\t0:00:00\t{rss}\t0\t0\t0\t0\t0\t0\t{cpu}\n")
    if log is not None:
        g = root / "logs" / f"{rel}.log"
        g.parent.mkdir(parents=True, exist_ok=True)
        g.write_text(log)


def test_a_resumed_simulation_counts_in_the_totals_and_not_in_the_medians(tmp_path):
    _job(tmp_path, "simulate/EDQD-M3/0", 100.0, 80.0, 300.0, "INFO edqd.run: run EDQD-M3 seed 0\n")
    _job(tmp_path, "simulate/EDQD-M3/1", 120.0, 100.0, 310.0, "INFO edqd.run: run EDQD-M3 seed 1\n")
    _job(tmp_path, "simulate/EDQD-M3/2", 30.0, 25.0, 400.0,
         "INFO edqd.run: resumed EDQD-M3 seed 2 from checkpoint.pkl at generation 700\n")
    _job(tmp_path, "workflow/optimum", 4.0, 2.0, 200.0)
    rows = {line.split(" | ")[0].lstrip("| "): line.strip("| ").split(" | ")
            for line in _script().timings(tmp_path).splitlines()[2:]}
    # rule, jobs, resumed, total_s, median_s, max_s, cpu_total_s, median_cpu_s, max_rss_mb, mean_load
    assert rows["simulate"] == ["simulate", "3", "1", "250.0", "110.0", "120.0", "205.0", "90.0", "400.0", "0.82"]
    assert rows["optimum"] == ["optimum", "1", "0", "4.0", "4.0", "4.0", "2.0", "2.0", "200.0", "0.50"]


def test_a_jobs_own_usage_line_wins_over_the_sampled_benchmark():
    """Snakemake's samples miss up to a job's last 30 s of CPU; the job's log ends with its own totals."""
    import tempfile

    from edqd._usage import usage_line

    with tempfile.TemporaryDirectory() as d:
        root = Path(d)
        own = usage_line({"cpu_s": 118.0, "user_s": 117.0, "sys_s": 1.0, "max_rss_mib": 250.5, "wall_s": 121.0})
        _job(root, "simulate/EDQD-M3/0", 120.0, 90.0, 240.0, f"INFO edqd.run: done\nINFO edqd.run: {own}\n")
        _job(root, "simulate/EDQD-M3/1", 100.0, 80.0, 300.0, "INFO edqd.run: an older edqd's log\n")
        rows = {line.split(" | ")[0].lstrip("| "): line.strip("| ").split(" | ")
                for line in _script().timings(root).splitlines()[2:]}
    assert rows["simulate"][6:9] == ["198.0", "99.0", "300.0"]  # 118 + 80 s, their median, the larger RSS
