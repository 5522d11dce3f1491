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
         "INFO edqd.run: resumed EDQD-M3 seed 2 from checkpoint.npz at generation 700\n")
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


def test_the_authors_arm_tables_quote_each_arm_and_the_paper_as_the_csvs_give_them(tmp_path):
    tables = tmp_path / "results/authors_code/tables"
    tables.mkdir(parents=True)
    (tables / "arm_runs.csv").write_text(
        "measure,treatment,paper_median,n_ours,median_ours,q1_ours,q3_ours,n_authors,median_authors,q1_authors,"
        "q3_authors,a12,a12_low,a12_high,p,p_holm,significant_holm\n"
        "n_occ_eog,EDQD-R,87,10,87.5,85,90,10,88,87,91,0.46,0.08,0.84,0.916308,1,False\n"
        "swarm_map_precision_elite,EDQD-M1,,10,0.66666,0.65,0.684,10,0.691,0.69,0.696,0,0,0,0.0079,0.18,False\n")
    (tables / "arm_pairs.csv").write_text(
        "table,comparison,measure,treatment_a,treatment_b,paper_direction,paper_p,paper_a12,paper_a12_distance,"
        "ours_direction,ours_p,ours_a12,ours_a12_low,ours_a12_high,authors_direction,authors_p,authors_a12,"
        "authors_a12_low,authors_a12_high,a12_difference,difference_low,difference_high,n\n"
        "Table 2 (tab:uniqB),n_occ,n_occ_eog,EDQD-R,EDQD-M1,<,9.21e-06,0.172203,0.327797,=,0.13,0.22,0,0.68,"
        "=,0.07,0.12,0,0.5,0.1,-0.22,0.52,10\n"
        "Table 5 (tab:precSM),swarm-map precision,swarm_map_precision_elite,EDQD-R,EDQD-M1,=,0.2,,0.083,<,0.001,"
        "0.04,0,0.36,<,0.0002,0,0,0,0.04,0,0.36,10\n")
    text = _script().authors_arm(tmp_path)
    assert text.startswith("Runs per treatment: 10 ")
    rows = [line.strip("| ").split(" | ") for line in text.splitlines() if line.startswith("| ")]
    assert rows[1] == ["n_occ_eog", "EDQD-R", "87", "87.5 [85, 90]", "88 [87, 91]", "0.46 [0.08, 0.84]", "0.92", "1"]
    assert rows[2] == ["swarm_map_precision_elite", "EDQD-M1", "", "0.667 [0.65, 0.684]", "0.691 [0.69, 0.696]",
                       "0 [0, 0]", "0.0079", "0.18"]
    assert rows[4] == ["Table 2", "n_occ_eog", "EDQD-R vs EDQD-M1", "< 0.172", "= 0.22 [0, 0.68]",
                       "= 0.12 [0, 0.5]", "0.1 [-0.22, 0.52]"]
    assert rows[5][3] == "= 0.5 ± 0.083"  # an "=" pair: the paper's p gives only the distance from 1/2
