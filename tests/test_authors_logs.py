"""The converter of the authors' logs (edqd.authors_logs) on small hand-made files in their format."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from edqd.authors_logs import AuthorsLogError, arm_metrics, convert, read_bestmap, read_converted, read_eog, write
from edqd.authors_record import elite_update_iteration

STEM = "20260101-120000_4242"
HEADER = ("generation,iteration,robot,birthday,ancestor_id,ancestor_birthday,cell_id,age,energy,sigma,maps,genomes,"
          "fitness,cells_in_map,dist_max,dist_pot_max,dist_total,com_rx,com_tx,obj_group0,obj_group1")
# L = 10, 3 robots, 4 generations (0..3). (generation, robot, birthday, cell_id, fitness); age = 10 g + 9 - birthday.
# Robot 2 goes inactive at the boundary of generation 2 (keeps birthday 10): age 19 in g = 2, 29 in g = 3.
EOG = [(0, 0, 0, 7, 0.0), (0, 1, 0, 7, 1.0), (0, 2, 0, 22, 0.0),
       (1, 0, 10, 7, 3.0), (1, 1, 10, 40, 2.0), (1, 2, 10, 41, 0.0),
       (2, 0, 20, 100, 5.0), (2, 1, 20, 100, 4.0), (2, 2, 10, 7, 0.0),
       (3, 0, 30, 100, 6.0), (3, 1, 30, 224, 2.0), (3, 2, 10, 99, 0.0)]


def eog_text(rows=EOG, lifetime: int = 10) -> str:
    lines = [HEADER]
    for g, r, b, cell, fit in rows:
        it = lifetime * g + lifetime - 1
        lines.append(f"{g},{it},{r},{b},{r},0,{cell},{it - b},0.000000,0.100000,1,1,{fit:.6f},3,12.000000,"
                     f"612.000000,40.000000,2,2,1,1")
    return "\n".join(lines) + "\n"


def bestmap_text(filled: dict[tuple[int, int], float]) -> str:
    """The authors' mapToString: offset, i/15, j/15, fitness (-1 empty), one row per cell in row-major order."""
    return "".join(f"{i * 15 + j},{i / 15:.6g},{j / 15:.6g},{filled.get((i, j), -1):g}\n"
                   for i in range(15) for j in range(15))


PROPS = ("# written by roborobo\n\n=\t\t\t \ngEvaluationTime = 10\ngInitialNumberOfRobots = 3\n"
         "gRandomSeed = 1234 # the seed\n")


def make_run(d: Path, maps: dict[int, dict[tuple[int, int], float]] | None = None, eog: str | None = None) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    (d / f"eog_{STEM}.csv").write_text(eog if eog is not None else eog_text())
    (d / f"properties_{STEM}.txt").write_text(PROPS)
    maps = {2: {(0, 7): 1.0, (2, 10): 3.0}, 3: {(0, 7): 1.0, (2, 10): 4.0, (6, 10): 5.0}} if maps is None else maps
    for g, m in maps.items():
        (d / f"bestmap_{STEM}_{g}.csv").write_text(bestmap_text(m))
    (d / "log.pipe").write_text("# random seed : 1234\n")  # not read
    return d


def test_fixture_updates_fall_where_the_files_are():
    # The hand-made files sit where the authors' 11-iteration cycle (L = 10) puts updates: generations 2 and 3.
    assert [g for g in range(5) if elite_update_iteration(g, 10) != -1] == [2, 3, 4]


def test_convert_reads_seed_cells_activity_and_the_later_bestmap(tmp_path):
    rec, fit = convert(make_run(tmp_path / "run"), "EDQD-M1", generations=4)
    assert rec.seed == 1234
    assert rec.treatment == "EDQD-M1"
    assert rec.generations == 4
    assert rec.eog_generation == 3
    np.testing.assert_array_equal(rec.eog_cell, [[6, 10], [14, 14], [6, 9]])
    np.testing.assert_array_equal(rec.eog_active, [True, True, False])
    np.testing.assert_array_equal(fit.eog_fitness, [6.0, 2.0, 0.0])
    # the later bestmap wins: (2, 10) = 4, and (6, 10) is filled only in _3
    assert rec.elite_fitness[2, 10] == 4.0
    assert rec.elite_fitness[6, 10] == 5.0
    assert rec.elite_fitness[0, 7] == 1.0
    assert int((rec.elite_fitness != -1).sum()) == 3
    # n_occ of the active robots' eog cells: g0 {7, 22}; g1 {7, 40, 41}; g2 {100} (robot 2 inactive); g3 {100, 224}
    np.testing.assert_array_equal(rec.n_occ_eog, [2, 3, 1, 2])
    np.testing.assert_array_equal(rec.elite_update_iteration, [-1, -1, 20, 31])
    np.testing.assert_array_equal(rec.elite_changed, [-1, -1, 2, 2])
    np.testing.assert_array_equal(rec.elite_filled_cells, [-1, -1, 2, 3])
    # generation 4's update (iteration 42) has no file (nothing changed): it is still the last update
    assert rec.elite_last_update_iteration == 42


def test_generations_cut_the_run_short_of_later_files(tmp_path):
    rec, _ = convert(make_run(tmp_path / "run"), "EDQD-R", generations=2)
    assert rec.eog_generation == 1
    assert rec.elite_fitness[2, 10] == 3.0
    assert rec.elite_fitness[6, 10] == -1
    assert rec.elite_last_update_iteration == 20
    np.testing.assert_array_equal(rec.eog_cell, [[0, 7], [2, 10], [2, 11]])
    with pytest.raises(AuthorsLogError, match=r"generations = 5 must be in \[1, 4\]"):
        convert(tmp_path / "run", "EDQD-R", generations=5)


def test_written_record_reads_back_as_our_authors_files(tmp_path):
    rec, fit = convert(make_run(tmp_path / "run"), "EDQD-M2")
    write(rec, fit, tmp_path / "out", source="run")
    back, fit2 = read_converted(tmp_path / "out")
    np.testing.assert_array_equal(back.elite_fitness, rec.elite_fitness)
    np.testing.assert_array_equal(back.n_occ_eog, rec.n_occ_eog)
    np.testing.assert_array_equal(fit2.eog_fitness, fit.eog_fitness)
    # this log.pipe has no boundary lines: no end cells, nothing checked
    assert np.isnan(fit2.n_occ_end).all()
    assert fit2.start_cells_checked == 0
    assert (tmp_path / "out" / "authors_history.csv").read_text().splitlines()[3] == "2,1,20,2,2"


def test_arm_metrics_table(tmp_path):
    a = make_run(tmp_path / "a")
    b = make_run(tmp_path / "b", maps={2: {(0, 7): 2.0}})
    for d, t in ((a, "EDQD-M1"), (b, "mEDEA-fps")):
        write(*convert(d, t), tmp_path / "out" / d.name)
    df = arm_metrics([tmp_path / "out" / "a", tmp_path / "out" / "b"])
    ra, rb = df.iloc[0], df.iloc[1]
    assert ra["n_occ_eog"] == 2
    assert ra["swarm_map_coverage_elite"] == pytest.approx(3 / 225)
    assert ra["swarm_map_qd_score_elite"] == pytest.approx(10.0)
    # mEDEA-fps' expressed map: the active robots' eog cells (6, 10) = 6 and (14, 14) = 2; the optimum over both
    # runs is (0, 7) 1, (2, 10) 4, (6, 10) 6, (14, 14) 2, so the elite map's precision is (1 + 1 + 5/6) / 3
    assert ra["swarm_map_precision_elite"] == pytest.approx((1 + 1 + 5 / 6) / 3)
    assert rb["expressed_precision_elite"] == pytest.approx(1.0)
    assert np.isnan(rb["swarm_map_precision_elite"])
    assert np.isnan(ra["n_occ_end"])  # no boundary lines in these logs


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace("3,39,2,10,2,0,99", "3,39,2,10,2,0,225"), r"eog_.*line 13: cell_id must be in \[0, 225\)"),
    (lambda t: t.replace("1,19,1,10", "1,18,1,10"), r"line 6: iteration 18 is not 10 \* 1 \+ 9"),
    (lambda t: t.replace("2,29,1,", "2,29,2,", 1), r"line 9: generation 2, robot 2: expected generation 2, robot 1"),
    (lambda t: "\n".join(t.splitlines()[:-1]) + "\n", r"11 rows, not a whole number of generations of 3"),
    (lambda t: t.replace("generation,", "gen,", 1), r"line 1: header must be"),
    (lambda t: t.replace("0,9,0,0,0,0,7,", "0,9,0,0,0,0,x,", 1), r"line 2: invalid literal"),
])
def test_malformed_eog_names_file_and_line(tmp_path, edit, message):
    d = make_run(tmp_path / "run", eog=edit(eog_text()))
    with pytest.raises(AuthorsLogError, match=message):
        convert(d, "EDQD-M1")


def test_malformed_bestmaps_and_properties(tmp_path):
    p = tmp_path / "b.csv"
    p.write_text(bestmap_text({}).replace("17,0.0666667,0.133333,-1", "17,0.0666667,0.133333,-2"))
    with pytest.raises(AuthorsLogError, match=r"b.csv, line 18: fitness -2 must be -1"):
        read_bestmap(p)
    p.write_text("\n".join(bestmap_text({}).splitlines()[:200]))
    with pytest.raises(AuthorsLogError, match="200 lines, need 225"):
        read_bestmap(p)
    p.write_text(bestmap_text({}).replace("\n1,0,", "\n2,0,", 1))
    with pytest.raises(AuthorsLogError, match="line 2: cell 1 must be"):
        read_bestmap(p)
    # a later file lower than an earlier one is no elite map
    d = make_run(tmp_path / "dec", maps={2: {(0, 7): 3.0}, 3: {(0, 7): 2.0}})
    with pytest.raises(AuthorsLogError, match="lower than in an earlier bestmap"):
        convert(d, "EDQD-M1")
    # a bestmap in a generation that holds no update (L = 10: generation 1) is not the authors'
    d = make_run(tmp_path / "g1", maps={1: {(0, 7): 3.0}})
    with pytest.raises(AuthorsLogError, match="no elite update falls in generation 1"):
        convert(d, "EDQD-M1")
    d = make_run(tmp_path / "seed")
    (d / f"properties_{STEM}.txt").write_text(PROPS.replace("1234", "12x"))
    with pytest.raises(AuthorsLogError, match=r"gRandomSeed = '12x', not an integer"):
        convert(d, "EDQD-M1")
    (d / f"properties_{STEM}.txt").write_text(PROPS + "this line is not a property\n")
    with pytest.raises(AuthorsLogError, match=r"line 7: not 'key = value'"):
        convert(d, "EDQD-M1")
    (d / f"properties_{STEM}.txt").unlink()
    with pytest.raises(AuthorsLogError, match=r"need exactly one properties_\*.txt, found 0"):
        convert(d, "EDQD-M1")


def test_read_eog_refuses_a_huge_file(tmp_path, monkeypatch):
    import edqd.authors_logs as al

    p = tmp_path / "eog_x.csv"
    p.write_text(eog_text())
    monkeypatch.setattr(al, "MAX_EOG_BYTES", 100)
    with pytest.raises(AuthorsLogError, match="more than the 100"):
        read_eog(p, 10, 3)
