"""The workflow's optimum, per-run metrics and statistics on hand-made runs (docs/metrics.md, "The workflow's ...").

The ``experiment`` fixture (conftest.py) holds six runs whose every metric is computed by hand below.
"""

import dataclasses
import json
import logging

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import (
    EMPTY,
    METRIC_COLUMNS,
    drop_missing,
    is_edqd,
    load_history,
    metrics_tables,
    omnibus_stats,
    optimum_of_runs,
    pairwise_columns,
    pairwise_stats,
    pairwise_table,
    run_metrics,
    swarm_map_of_run,
)
from edqd.record import RunFileError

TREATMENTS3 = ["EDQD-R", "EDQD-M1", "mEDEA-fps"]


def test_is_edqd():
    assert [is_edqd(t) for t in ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")] == [True] * 4 + [False]


# ---------------------------------------------------------------------------------------------------------
# optimum
# ---------------------------------------------------------------------------------------------------------


def test_optimum_uses_edqd_localmaps_and_medea_expressed_maps(experiment):
    runs, _, _ = experiment
    opt = optimum_of_runs(runs)
    expected = np.full((15, 15), EMPTY, np.float32)
    expected[0, 0] = 4.0  # EDQD-M1 seed 0's LocalMap
    expected[1, 1] = 2.0  # mEDEA-fps seed 0's expressed map (above EDQD-M1's LocalMap entry 1.0)
    expected[2, 2] = 0.0  # only fitness-0 entries
    np.testing.assert_array_equal(opt, expected)


def test_optimum_ignores_edqd_expressed_maps_and_medea_localmaps(make_run):
    edqd = make_run("EDQD-R", 0, localmaps=[(0, 0, 0, 1.0)], cells=[(7, 7), (0, 0), (0, 0)], fitness=[9, 0, 0])
    fps = make_run("mEDEA-fps", 0, localmaps=[(0, 5, 5, 9.0)], cells=[(0, 0)] * 3, fitness=[1, 1, 1])
    opt = optimum_of_runs([edqd, fps])
    assert opt[7, 7] == EMPTY  # an EDQD robot's expressed behaviour is not part of the optimum
    assert opt[5, 5] == EMPTY  # the simulator's LocalMaps of mEDEA-fps are not either
    assert opt[0, 0] == 1.0


def test_optimum_of_no_runs_is_an_error():
    with pytest.raises(ValueError, match="at least one map"):
        optimum_of_runs([])


# ---------------------------------------------------------------------------------------------------------
# per-run metrics
# ---------------------------------------------------------------------------------------------------------

EXPECTED = {  # (treatment, seed): the metrics computed by hand (see the fixture's docstring and the comments)
    ("EDQD-R", 0): dict(n_active=3, n_occ=2, localmap_precision=0.5,  # robots 2/4, 1/4, 0/0 -> 1 (optimum 0)
                        swarm_map_coverage=2 / 225, swarm_map_precision=0.75, swarm_map_qd_score=2.0,
                        expressed_qd_score=7.0, mean_fitness=8 / 3, max_fitness=5.0),
    ("EDQD-R", 1): dict(n_active=3, n_occ=3, localmap_precision=0.25,  # two robots' maps are empty: left out
                        swarm_map_coverage=1 / 225, swarm_map_precision=0.25, swarm_map_qd_score=1.0,
                        expressed_qd_score=3.0, mean_fitness=1.0, max_fitness=1.0),
    ("EDQD-M1", 0): dict(n_active=3, n_occ=2, localmap_precision=0.75,  # median of 4/4 and 1/2
                         swarm_map_coverage=2 / 225, swarm_map_precision=0.75, swarm_map_qd_score=5.0,
                         expressed_qd_score=5.0, mean_fitness=2.0, max_fitness=4.0),
    ("EDQD-M1", 1): dict(n_active=2, n_occ=1, localmap_precision=0.75,  # the inactive robot's map counts
                         swarm_map_coverage=1 / 225, swarm_map_precision=0.75, swarm_map_qd_score=3.0,
                         expressed_qd_score=3.0, mean_fitness=3.0, max_fitness=3.0),
    ("mEDEA-fps", 0): dict(n_active=3, n_occ=3, expressed_precision=0.75,  # (2/2 + 1/4 + 0/0 -> 1) / 3
                           expressed_qd_score=3.0, mean_fitness=1.0, max_fitness=2.0),
    ("mEDEA-fps", 1): dict(n_active=3, n_occ=1, expressed_precision=0.5, expressed_qd_score=2.0,
                           mean_fitness=2.0, max_fitness=2.0),
}


@pytest.mark.parametrize("key", list(EXPECTED), ids=lambda k: f"{k[0]}-{k[1]}")
def test_run_metrics_match_hand_computed_values(experiment, key):
    runs, _, _ = experiment
    opt = optimum_of_runs(runs)
    run = next(r for r in runs if (r.treatment, r.seed) == key)
    row = run_metrics(run, opt)
    assert list(row) == list(METRIC_COLUMNS)
    for col, want in EXPECTED[key].items():
        assert row[col] == pytest.approx(want), col
    edqd_only = ("localmap_precision", "swarm_map_coverage", "swarm_map_precision", "swarm_map_qd_score")
    for col in edqd_only if key[0] == "mEDEA-fps" else ("expressed_precision",):
        assert np.isnan(row[col]), col


def test_run_metrics_rejects_a_swarm_map_that_is_not_the_swarm_map_of_the_localmaps(make_run):
    run = make_run("EDQD-M2", 0, localmaps=[(0, 0, 0, 2.0)])
    sm = run.swarm_map_fitness.copy()
    sm[0, 0] = 3.0
    run = dataclasses.replace(run, swarm_map_fitness=sm)
    with pytest.raises(RunFileError, match=r"bad\.npz: swarm_map_fitness is not the swarm-map of localmap_fitness"):
        run_metrics(run, optimum_of_runs([run]), "bad.npz")


def test_the_swarm_map_is_checked_under_the_run_s_own_merge_rule(make_run):
    """merge_fit_epsilon 1 (Q5): robot 1's fitness 1 at a tie-break of 0 takes the cell from robot 0's 2."""
    run = make_run("EDQD-M1", 0, localmaps=[(0, 0, 0, 2.0), (1, 0, 0, 1.0)])
    pos = run.localmap_position.copy()
    pos[0, 0, 0], pos[1, 0, 0] = (0.25, 0.25), (0.5, 0.5)  # 0.25 is 1/28 from 2/7; 0.5 = 7/14 is on a multiple
    run = dataclasses.replace(run, localmap_position=pos)
    assert swarm_map_of_run(run)[0, 0] == 2.0  # the authors' merge: strictly higher fitness only
    config = json.dumps({"evo": {"n_bins": 15, "bin_scale": 14.5, "merge_fit_epsilon": 1.0}})
    sm = run.swarm_map_fitness.copy()
    sm[0, 0] = 1.0
    run = dataclasses.replace(run, config_json=config, swarm_map_fitness=sm)
    assert swarm_map_of_run(run)[0, 0] == 1.0
    row = run_metrics(run, optimum_of_runs([run]), "eps.npz")  # accepted: the stored map is the run's swarm-map
    assert row["swarm_map_qd_score"] == 1.0


def test_run_metrics_rejects_an_optimum_from_other_runs(make_run):
    run = make_run("EDQD-M2", 0, localmaps=[(0, 0, 0, 2.0)])
    with pytest.raises(ValueError, match="optimum must be computed over a set"):
        run_metrics(run, np.full((15, 15), EMPTY, np.float32))


def test_metrics_tables_from_files(experiment):
    runs, run_paths, history_paths = experiment
    opt = optimum_of_runs(runs)
    # shuffled input order: the outputs are in the paper's treatment order, then by seed
    order = [5, 2, 0, 4, 1, 3]
    metrics, history, maps, localmaps = metrics_tables([run_paths[k] for k in order],
                                                       [history_paths[k] for k in order], opt)
    assert list(metrics.columns) == list(METRIC_COLUMNS)
    assert list(zip(metrics["treatment"], metrics["seed"], strict=True)) == list(EXPECTED)
    assert list(history.columns) == ["treatment", "seed", "generation", "active", "n_occ", "mean_fitness",
                                     "swarm_map_coverage", "qd_score"]
    assert len(history) == 6 * 3
    np.testing.assert_array_equal(maps["treatment"], metrics["treatment"].to_numpy())
    np.testing.assert_array_equal(maps["seed"], metrics["seed"].to_numpy())
    assert maps["expressed"].shape == maps["swarm_map"].shape == (6, 15, 15)
    assert np.all(maps["swarm_map"][metrics["treatment"].to_numpy() == "mEDEA-fps"] == EMPTY)
    assert list(localmaps.columns) == ["treatment", "seed", "robot", "active", "filled_cells", "precision"]
    assert len(localmaps) == 4 * 3  # the EDQD runs' robots; mEDEA-fps has no LocalMaps
    r0 = localmaps[(localmaps["treatment"] == "EDQD-R") & (localmaps["seed"] == 0)]
    np.testing.assert_allclose(r0["precision"], [0.5, 0.25, 1.0])  # robot 2: optimum 0 -> a perfect match
    assert list(r0["filled_cells"]) == [1, 1, 1]
    m1 = localmaps[(localmaps["treatment"] == "EDQD-M1") & (localmaps["seed"] == 1)]
    assert list(m1["active"]) == [True, True, False]
    assert np.isnan(m1["precision"].iloc[0])  # an empty LocalMap has no precision
    for (t, s), g in localmaps.groupby(["treatment", "seed"]):
        want = metrics.loc[(metrics["treatment"] == t) & (metrics["seed"] == s), "localmap_precision"].item()
        assert np.nanmedian(g["precision"]) == pytest.approx(want)
    k = 2  # EDQD-M1 seed 0
    assert maps["swarm_map"][k, 0, 0] == 4.0
    assert maps["expressed"][k, 1, 1] == 1.0


def test_metrics_tables_rejects_a_duplicate_run(experiment):
    runs, run_paths, history_paths = experiment
    with pytest.raises(ValueError, match="both hold EDQD-R seed 0"):
        metrics_tables([run_paths[0], run_paths[0]], [history_paths[0]] * 2, optimum_of_runs(runs))


def test_metrics_tables_rejects_mismatched_lists(experiment):
    runs, run_paths, history_paths = experiment
    with pytest.raises(ValueError, match="history_paths: got 1 files for 2 runs"):
        metrics_tables(run_paths[:2], history_paths[:1], optimum_of_runs(runs))


def test_history_must_have_one_row_per_generation(tmp_path, make_run, write_run, record):
    _, hist = write_run(tmp_path, make_run("EDQD-R", 0, generations=3))
    assert len(load_history(hist, 3)) == 3
    with pytest.raises(RunFileError, match=r"history\.csv: 3 rows, expected one per generation \(4\)"):
        load_history(hist, 4)
    with pytest.raises(RunFileError, match="missing"):
        load_history(tmp_path / "nope.csv")
    pd.DataFrame({"generation": [0]}).to_csv(hist, index=False)
    record(hist)
    with pytest.raises(RunFileError, match="lacks columns"):
        load_history(hist)


@pytest.mark.parametrize("damage", ["truncated", "garbage", "a row less", "no record"])
def test_a_damaged_history_is_refused_by_its_record(tmp_path, make_run, write_run, damage):
    """run.json records history.csv's rows and hash: a truncated or garbage one never passes as a whole run."""
    _, hist = write_run(tmp_path, make_run("EDQD-R", 0, generations=3))
    data = hist.read_bytes()
    if damage == "truncated":
        hist.write_bytes(data[: len(data) * 2 // 3])
    elif damage == "garbage":
        hist.write_bytes(b"\x00garbage" * 20)
    elif damage == "a row less":
        hist.write_bytes(data[: data.rstrip(b"\n").rindex(b"\n") + 1])
    else:
        (hist.parent / "run.json").unlink()
    match = (rf"{hist}: no run\.json beside it records its rows and hash" if damage == "no record"
             else rf"{hist}: damaged: \d+ rows, sha256 \w+\.\.\., but run\.json records 3 rows")
    with pytest.raises(RunFileError, match=match):
        load_history(hist)


def test_a_history_that_disagrees_with_run_npz_is_refused(tmp_path, make_run, write_run):
    run = make_run("EDQD-R", 0, cells=[(0, 0), (1, 1), (2, 2)])
    rp, hp = write_run(tmp_path, run, n_occ_per_gen=[3, 3, 2])  # run.npz says 3 at the end
    with pytest.raises(RunFileError, match=rf"{hp}: not the history of {rp}: its last n_occ is 2, the run's 3"):
        metrics_tables([rp], [hp], optimum_of_runs([run]))


@pytest.mark.parametrize("column", ["active", "n_occ", "mean_fitness", "swarm_map_coverage", "qd_score"])
def test_histories_in_another_order_than_their_runs_are_refused(experiment, record, column):
    """Each compared value alone tells two runs' histories apart (here: made to differ only in it)."""
    runs, run_paths, history_paths = experiment
    metrics_tables(run_paths, history_paths, optimum_of_runs(runs))  # in order: accepted
    h = pd.read_csv(history_paths[1])
    h.loc[h.index[-1], column] += 1
    h.to_csv(history_paths[1], index=False)
    record(history_paths[1])
    with pytest.raises(RunFileError, match=rf"not the history of {run_paths[1]}: its last {column}"):
        metrics_tables(run_paths, history_paths, optimum_of_runs(runs))


# ---------------------------------------------------------------------------------------------------------
# statistics
# ---------------------------------------------------------------------------------------------------------


def _metrics(experiment):
    runs, run_paths, history_paths = experiment
    return metrics_tables(run_paths, history_paths, optimum_of_runs(runs))[0]


def test_pairwise_stats_n_occ_covers_every_treatment_and_matches_pairwise_table(experiment):
    metrics = _metrics(experiment)
    table = pairwise_stats(metrics, "n_occ", TREATMENTS3, 0.05)
    assert list(table.columns) == ["metric", *pairwise_columns()]
    assert list(zip(table["treatment_a"], table["treatment_b"], strict=True)) == [
        ("EDQD-R", "EDQD-M1"), ("EDQD-R", "mEDEA-fps"), ("EDQD-M1", "mEDEA-fps")]
    ref = pairwise_table(metrics.rename(columns={"n_occ": "value"})[["treatment", "value"]], order=TREATMENTS3)
    pd.testing.assert_frame_equal(table.drop(columns="metric"), ref)


def test_pairwise_stats_precision_leaves_out_medea_and_missing_values(experiment, caplog):
    metrics = _metrics(experiment)
    metrics.loc[(metrics["treatment"] == "EDQD-R") & (metrics["seed"] == 1), "localmap_precision"] = np.nan
    with caplog.at_level(logging.WARNING, logger="edqd.analysis"):
        table = pairwise_stats(metrics, "localmap_precision", TREATMENTS3, 0.05)
    assert list(zip(table["treatment_a"], table["treatment_b"], strict=True)) == [("EDQD-R", "EDQD-M1")]
    assert table.loc[0, "n_a"] == 1
    assert table.loc[0, "n_b"] == 2
    assert "leaving out 1 runs with no value: EDQD-R seed 1" in caplog.text


def test_pairwise_stats_with_fewer_than_two_treatments_is_empty(experiment):
    table = pairwise_stats(_metrics(experiment), "swarm_map_precision", ["EDQD-R", "mEDEA-fps"], 0.05)
    assert table.empty
    assert list(table.columns) == ["metric", *pairwise_columns()]  # the same columns as a full table


def test_pairwise_stats_of_constant_groups_does_not_crash():
    metrics = pd.DataFrame({"treatment": ["EDQD-R"] * 3 + ["EDQD-M1"] * 3, "seed": [0, 1, 2] * 2,
                            "n_occ": [5] * 6})
    table = pairwise_stats(metrics, "n_occ", ["EDQD-R", "EDQD-M1"], 0.05)
    assert table.loc[0, "test"] == "none"
    assert table.loc[0, "p"] == 1.0
    assert table.loc[0, "direction"] == "="


def test_unknown_comparison_and_column_are_named(experiment):
    with pytest.raises(ValueError, match="comparison: got 'n_occupied'"):
        pairwise_stats(_metrics(experiment), "n_occupied", TREATMENTS3, 0.05)
    with pytest.raises(ValueError, match="metric 'nope' is not a column"):
        drop_missing(_metrics(experiment), "nope", TREATMENTS3)


def test_omnibus_kruskal_wallis_matches_scipy(experiment):
    from scipy import stats

    metrics = _metrics(experiment)
    om = omnibus_stats(metrics, TREATMENTS3, 0.05)
    assert list(om["metric"]) == ["n_occ", "localmap_precision", "swarm_map_precision"]
    groups = [metrics.loc[metrics["treatment"] == t, "n_occ"].to_numpy() for t in TREATMENTS3]
    ref = stats.kruskal(*groups)
    row = om.iloc[0]
    assert row["treatments"] == "EDQD-R, EDQD-M1, mEDEA-fps"
    assert row["n"] == 6
    assert row["statistic"] == pytest.approx(ref.statistic)
    assert row["p"] == pytest.approx(ref.pvalue)
    assert row["significant"] == (ref.pvalue < 0.05)


def test_omnibus_of_identical_values_is_p_one():
    metrics = pd.DataFrame({"treatment": ["EDQD-R", "EDQD-M1"] * 2, "seed": [0, 0, 1, 1], "n_occ": [4] * 4,
                            "localmap_precision": np.nan, "swarm_map_precision": np.nan})
    om = omnibus_stats(metrics, ["EDQD-R", "EDQD-M1"], 0.05)
    assert list(om["metric"]) == ["n_occ"]  # the precisions have no values at all
    assert np.isnan(om.loc[0, "statistic"])
    assert om.loc[0, "p"] == 1.0
    assert not om.loc[0, "significant"]
