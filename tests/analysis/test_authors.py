"""The authors' measurements as analysis definitions (edqd.analysis._authors), on hand-made maps and tiny runs."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.analysis import (
    AUTHORS_METRIC_COLUMNS,
    EMPTY,
    authors_metrics,
    authors_run_metrics,
    elite_optimum,
    elite_swarm_map,
    eog_n_occ,
    n_occ,
)
from edqd.authors_record import read_authors
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.run import run
from edqd.sim import SimConfig

B = 3


def fmap(cells: dict[tuple[int, int], float]) -> np.ndarray:
    m = np.full((B, B), EMPTY, np.float32)
    for c, f in cells.items():
        m[c] = f
    return m


def test_the_elite_optimum_is_the_best_over_elite_and_expressed_maps():
    a, b = fmap({(0, 0): 2.0, (1, 1): 5.0}), fmap({(0, 0): 4.0})
    expressed = fmap({(2, 2): 1.0, (1, 1): 7.0})
    opt = elite_optimum([a, b], [expressed], n_bins=B)
    np.testing.assert_array_equal(opt, fmap({(0, 0): 4.0, (1, 1): 7.0, (2, 2): 1.0}))
    np.testing.assert_array_equal(elite_optimum([a, b], n_bins=B), fmap({(0, 0): 4.0, (1, 1): 5.0}))


def test_authors_metrics_of_a_hand_made_elite_map():
    elite = fmap({(0, 0): 2.0, (1, 1): 7.0})
    opt = fmap({(0, 0): 4.0, (1, 1): 7.0, (2, 2): 1.0})
    cells = np.array([[0, 0], [0, 0], [2, 1], [1, 2]])
    m = authors_metrics(elite, cells, np.array([True, True, True, False]), opt, n_bins=B)
    assert m["n_occ_eog"] == 2  # (0, 0) twice and (2, 1); the inactive robot's (1, 2) does not count
    assert m["swarm_map_precision_elite"] == pytest.approx((0.5 + 1.0) / 2)
    assert m["swarm_map_coverage_elite"] == pytest.approx(2 / 9)
    assert m["swarm_map_qd_score_elite"] == 9.0
    assert np.isnan(authors_metrics(elite, cells, np.ones(4, bool), None, n_bins=B)["swarm_map_precision_elite"])


def test_eog_n_occ_counts_cells_as_n_occ_does():
    cells, active = np.array([[1, 2], [1, 2], [0, 2]]), np.array([True, True, True])
    assert eog_n_occ(cells, active, B) == n_occ(cells, active, B) == 2


def test_elite_swarm_map_refuses_a_stack_or_a_bad_cell():
    with pytest.raises(ValueError, match="shape"):
        elite_swarm_map(np.full((2, B, B), EMPTY), n_bins=B)
    with pytest.raises(ValueError, match="EMPTY"):
        elite_swarm_map(fmap({(0, 0): -3.0}), n_bins=B)


def test_authors_run_metrics_of_tiny_runs(tmp_path):
    sim = SimConfig(n_robots=6, token_counts=(4, 4), arena_radius=60.0, robot_init_area=(460, 460, 80, 80),
                    token_init_size=(120, 120))
    cfg = RunConfig(sim=sim, evo=EvoConfig(dist_norm_radius=60.0), lifetime=30, generations=4, log_every=100)
    dirs = []
    for t in ("EDQD-M3", "mEDEA-fps"):
        run(cfg, t, 0, tmp_path / t)
        dirs.append(tmp_path / t)
    df = authors_run_metrics(dirs)
    assert tuple(df.columns) == AUTHORS_METRIC_COLUMNS
    edqd, fps = df.iloc[0], df.iloc[1]
    assert 0 < edqd["swarm_map_precision_elite"] <= 1
    assert np.isnan(edqd["expressed_precision_elite"])
    assert np.isnan(fps["swarm_map_precision_elite"])
    assert 0 < fps["expressed_precision_elite"] <= 1
    rec = read_authors(dirs[0])
    assert edqd["n_occ_eog"] == eog_n_occ(rec.eog_cell, rec.eog_active) == rec.n_occ_eog[-1]
    from edqd.maps import n_occ as n_occ_of
    from edqd.record import RUN_FILE, read_run

    r = read_run(dirs[0] / RUN_FILE)
    assert edqd["n_occ_end"] == n_occ_of(r.behaviour_cell, r.active)  # runs.csv's n_occ: the end normaliser


def test_edqd_authors_compare_writes_both_tables_and_refuses_another_n(tmp_path):
    """`edqd authors-compare` on tiny runs of ours and a hand-made arm table of the same treatments and seeds."""
    import pandas as pd

    from edqd import cli

    sim = SimConfig(n_robots=6, token_counts=(4, 4), arena_radius=60.0, robot_init_area=(460, 460, 80, 80),
                    token_init_size=(120, 120))
    cfg = RunConfig(sim=sim, evo=EvoConfig(dist_norm_radius=60.0), lifetime=30, generations=4, log_every=100)
    dirs, rows = [], []
    for t in ("EDQD-M3", "mEDEA-fps"):
        for s in (0, 1):
            run(cfg, t, s, tmp_path / t / str(s))
            dirs.append(str(tmp_path / t / str(s)))
            e = t != "mEDEA-fps"
            rows.append({"treatment": t, "seed": s, "n_occ_eog": 3 + s, "n_occ_end": 4 - s,
                         "swarm_map_coverage_elite": 0.5 if e else np.nan,
                         "swarm_map_qd_score_elite": 10.0 + s if e else np.nan,
                         "swarm_map_precision_elite": 0.8 + s / 10 if e else np.nan,
                         "expressed_precision_elite": np.nan if e else 0.7})
    arm = tmp_path / "arm.csv"
    pd.DataFrame(rows, columns=list(AUTHORS_METRIC_COLUMNS)).to_csv(arm, index=False)
    out = [str(tmp_path / "t" / n) for n in ("arm_runs.csv", "arm_pairs.csv", "comparison.html")]
    assert cli.main(["authors-compare", "--arm", str(arm), "--runs", *dirs, "--out", *out]) == 0
    runs = pd.read_csv(out[0])
    assert set(runs["treatment"]) == {"EDQD-M3", "mEDEA-fps"}
    assert (runs["n_ours"] == 2).all()
    assert (runs["n_authors"] == 2).all()
    assert "EDQD-M3" in (tmp_path / "t" / "comparison.html").read_text()
    pairs = pd.read_csv(out[1])  # of the paper's pairs only Table 2's EDQD-M3 vs mEDEA-fps, under both normalisers
    assert sorted(pairs["measure"]) == ["n_occ_end", "n_occ_eog"]
    assert set(zip(pairs["treatment_a"], pairs["treatment_b"], strict=True)) == {("EDQD-M3", "mEDEA-fps")}
    # another N in the arm: refused, naming the treatment and both counts
    pd.DataFrame(rows[:3], columns=list(AUTHORS_METRIC_COLUMNS)).to_csv(arm, index=False)
    assert cli.main(["authors-compare", "--arm", str(arm), "--runs", *dirs, "--out", *out]) == 2
