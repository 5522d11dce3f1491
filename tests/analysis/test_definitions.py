"""The measurement definitions (ours, authors) and run counts of the paper's tables: the layout, the authors'
runs.csv on hand-made runs, and the page that puts every view side by side."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import EMPTY, METRIC_COLUMNS
from edqd.analysis._definitions import (
    DEFINITIONS,
    analysis_ns,
    authors_runs_table,
    definitions_page,
    parse_view,
    view_prefix,
    views,
)
from edqd.authors_record import NONE, AuthorsRecord

B = 15


@pytest.mark.parametrize(("seeds", "ns"), [(1, [1]), (2, [2]), (30, [30]), (31, [30, 31]), (40, [30, 31, 40])])
def test_the_run_counts_are_30_and_31_where_the_seeds_allow(seeds, ns):
    assert analysis_ns(seeds) == ns


def test_todays_view_keeps_todays_paths_and_every_other_has_its_prefix():
    assert [(v.definition, v.n, v.prefix) for v in views(31)] == [
        ("ours", 30, ""), ("authors", 30, "authors/"), ("ours", 31, "n31/"), ("authors", 31, "n31/authors/")]
    assert [v.prefix for v in views(2)] == ["", "authors/"]
    assert parse_view("n31/authors/", 31).label == "authors, N = 31"
    assert set(DEFINITIONS) == {"ours", "authors"}


@pytest.mark.parametrize(("call", "message"), [
    (lambda: analysis_ns(0), "seeds: got 0, allowed: an integer >= 1"),
    (lambda: analysis_ns(2.5), "seeds: got 2.5"),
    (lambda: view_prefix("paper", 30, 31), "definition: got 'paper', allowed: \\['ours', 'authors'\\]"),
    (lambda: view_prefix("ours", 31, 30), "n: got 31, allowed for seeds = 30: \\[30\\]"),
    (lambda: parse_view("n31/", 2), "view: got 'n31/', allowed for seeds = 2"),
])
def test_a_bad_definition_count_or_view_is_refused_naming_it(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def _authors(run, elite: dict[tuple[int, int], float], eog_cells, eog_active=None) -> AuthorsRecord:
    """A hand-made authors record of ``run``: the elite map's fitness per cell, the eog cells of its robots."""
    n = run.n_robots
    fit = np.full((B, B), EMPTY, np.float32)
    for (i, j), f in elite.items():
        fit[i, j] = f
    g = run.generations
    none = np.full(g, NONE, np.int64)
    return AuthorsRecord(
        elite_fitness=fit, elite_position=np.zeros((B, B, 2)), elite_genome=np.zeros((B, B, 4), np.float32),
        elite_sigma=np.zeros((B, B), np.float32), elite_robot=np.full((B, B), -1, np.int32),
        elite_birth=np.zeros((B, B), np.int32), elite_last_update_iteration=0,
        eog_cell=np.asarray(eog_cells, np.int64),
        eog_active=np.ones(n, bool) if eog_active is None else np.asarray(eog_active, bool),
        eog_generation=g - 1, recorded_from=0, treatment=run.treatment, seed=run.seed, generations=g,
        n_occ_eog=none, elite_update_iteration=none, elite_changed=none, elite_filled_cells=none)


@pytest.fixture
def authors_runs(tmp_path, make_run, write_run):
    """EDQD-R seed 0: its final LocalMaps hold 2 in cell (0, 0), lower than the 5 its elite map kept from earlier;
    its three robots all insert into one cell but their eog cells (start normaliser) are three. EDQD-R seed 1:
    elite 4 in (0, 0). mEDEA-fps seed 0: its expressed map holds 3 in (1, 1)."""
    spec = [
        (make_run("EDQD-R", 0, localmaps=[(0, 0, 0, 2.0), (1, 0, 0, 1.0)], cells=[(0, 0), (0, 0), (0, 0)],
                  fitness=[2, 1, 1]), {(0, 0): 5.0}, [(0, 0), (0, 7), (0, 13)]),
        (make_run("EDQD-R", 1, localmaps=[(0, 0, 0, 4.0)], cells=[(0, 0), (1, 0), (2, 0)], fitness=[4, 1, 1]),
         {(0, 0): 4.0}, [(0, 0), (1, 0), (2, 0)]),
        (make_run("mEDEA-fps", 0, cells=[(1, 1), (1, 1), (2, 2)], fitness=[3, 1, 0]), {}, [(1, 1), (1, 1), (2, 2)]),
    ]
    dirs = []
    for run, elite, eog in spec:
        npz, _ = write_run(tmp_path / "runs", run)
        _authors(run, elite, eog).write(npz.parent)
        dirs.append(npz.parent)
    return dirs


def test_the_authors_runs_csv_has_todays_columns_and_the_authors_values(authors_runs):
    t = authors_runs_table(authors_runs)
    assert tuple(t.columns) == METRIC_COLUMNS
    r0, r1, fps = (t.iloc[i] for i in range(3))
    # the elite map keeps the 5 that a later, worse LocalMap (2) lost: the optimum (elite) is 5, not 4 or 2
    assert r0["swarm_map_precision"] == pytest.approx(1.0)
    assert r1["swarm_map_precision"] == pytest.approx(4 / 5)
    assert r0["localmap_precision"] == pytest.approx(0.3)  # 2/5 and 1/5 (robot 2's map is empty: left out)
    assert r0["swarm_map_qd_score"] == 5.0
    assert r0["swarm_map_coverage"] == pytest.approx(1 / B**2)
    # n_occ of the eog cells: the robots that insert into one cell end in three distance bins by their start
    assert [r0["n_occ"], r1["n_occ"], fps["n_occ"]] == [3, 3, 2]
    assert fps["expressed_precision"] == pytest.approx(1.0)  # its own 3 is the optimum (elite) in (1, 1)
    assert np.isnan(fps["swarm_map_precision"])
    assert np.isnan(r0["expressed_precision"])
    # no definition's columns are today's
    assert r0["mean_fitness"] == pytest.approx(4 / 3)
    assert fps["max_fitness"] == 3


def test_the_authors_n_active_and_n_occ_are_the_eog_activity(tmp_path, make_run, write_run):
    run = make_run("EDQD-M1", 0, localmaps=[(0, 0, 0, 1.0)], cells=[(0, 0), (0, 1), (0, 2)], fitness=[1, 1, 1])
    npz, _ = write_run(tmp_path, run)
    _authors(run, {(0, 0): 1.0}, [(0, 0), (0, 1), (0, 2)], eog_active=[True, False, True]).write(npz.parent)
    t = authors_runs_table([npz.parent])
    assert (t.loc[0, "n_active"], t.loc[0, "n_occ"]) == (2, 2)


def test_the_authors_table_refuses_no_runs_and_a_run_given_twice(authors_runs):
    with pytest.raises(ValueError, match="runs: no runs given"):
        authors_runs_table([])
    with pytest.raises(ValueError, match="both hold EDQD-R seed 0"):
        authors_runs_table([authors_runs[0], authors_runs[0]])


def test_the_page_shows_every_view_beside_the_paper(experiment):
    from edqd.analysis import z_comparison
    from edqd.analysis._aggregate import metrics_tables, optimum_of_runs, pairwise_stats
    from edqd.record import read_run

    _, run_paths, hist_paths = experiment
    metrics = metrics_tables(run_paths, hist_paths, optimum_of_runs([read_run(p) for p in run_paths]))[0]
    treatments = ["EDQD-R", "EDQD-M1", "mEDEA-fps"]
    stats = {k: pairwise_stats(metrics, k, treatments, 0.05)
             for k in ("n_occ", "localmap_precision", "swarm_map_precision")}
    z = z_comparison(metrics, stats, treatments)
    other = metrics.assign(n_occ=metrics["n_occ"] + 100)
    text = definitions_page([("ours, N = 2", metrics, z), ("authors, N = 2", other, z.iloc[:0])], drawn_seed=0)
    for s in ("ours, N = 2", "authors, N = 2", "Table 2 (uniqB)", "Table 5 (swarmP)", "EDQD-R vs EDQD-M1"):
        assert s in text, s
    # Table 3: the paper's count / median, then each view's drawn run and median
    m = metrics.loc[metrics["treatment"] == "EDQD-R", "n_occ"]
    assert f"{int(m.iloc[0]) + 100} / {float(m.median()) + 100:g}" in text
    assert pd.notna(z["dz_sqrt2"]).any() or z["paper_at_floor"].any()
