"""n_occ with the end-position normaliser from the authors' log.pipe (edqd.authors_logs), on hand-made logs.

L = 10, 2 robots, both active in generations 0-2, the arena 1000 x 1000 (c = (500, 500), D = |P - c| + 500). Per
(generation, robot): tokens (n0, n1), the eog's dist_max, dist_pot_max (the start normaliser) and cell_id; then the
boundary line at iteration 10 (g + 1): the end position and maxDist. Robot 0 in generation 1 starts at (500, 300)
(D = 700): d = 140 gives distance bin 2 (140 / 700 x 14.5 = 2.9), its start cell 10 x 15 + 2 = 152 (ratio 3/4: bin
10); it ends at the centre (D = 500): d = 141 gives bin 4 (4.09). So its start and end fall in different bins.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from edqd.authors_logs import AuthorsLogError, arm_metrics, convert, write

from .test_authors_logs import HEADER, STEM

END_EOG = [  # g, robot, n0, n1, dist_max, dist_pot_max, cell_id
    (0, 0, 1, 1, 10, 600.0, 105), (0, 1, 2, 0, 0, 650.0, 210),
    (1, 0, 3, 1, 140, 700.0, 152), (1, 1, 0, 0, 0, 900.0, 105),
    (2, 0, 0, 5, 250, 500.0, 7), (2, 1, 1, 3, 30, 900.0, 45)]
END_LINES = [  # iteration, robot, x, y, maxDist
    (10, 0, 500.0, 300.0, 11), (10, 1, 100.0, 500.0, 0),
    (20, 0, 500.0, 500.0, 141), (20, 1, 900.0, 500.0, 0),
    (30, 0, 500.0, 100.0, 251), (30, 1, 500.0, 500.0, 31)]
PROPS = "gEvaluationTime = 10\ngInitialNumberOfRobots = 2\ngRandomSeed = 5\ngScreenWidth = 1000\ngScreenHeight = 1000\n"


def end_run(d: Path, eog=END_EOG, lines=END_LINES, swap: bool = False) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    rows = [HEADER]
    for g, r, n0, n1, dmax, dpot, cell in eog:
        it = 10 * g + 9
        rows.append(f"{g},{it},{r},{10 * g},{r},0,{cell},9,400.000000,0.100000,1,1,{n0 + n1:.6f},3,{dmax:.6f},"
                    f"{dpot:.6f},40.000000,2,2,{n0},{n1}")
    (d / f"eog_{STEM}.csv").write_text("\n".join(rows) + "\n")
    (d / f"properties_{STEM}.txt").write_text(PROPS)
    log = ["# =-= LOG DATA", "# random seed : 5", "10,0::10,genome,0.1,0.2,", "10,0::10,status,active"]
    for it, r, x, y, dmax in lines:
        x0 = x + 1 if swap and it == 20 and r == 1 else x
        log.append(f"{it},{r}::{it - 10},age,10,energy,400.000000,rxMapListSize,1,rxGenomesListSize,0,sigma,0.100000,"
                   f"x_init,{x0:.6f},y_init,{y:.6f},x_current,{x:.6f},y_current,{y:.6f},dist,0.000000,"
                   f"maxDist,{dmax:.6f},groupId,0,fitnessValue,0.000000")
    log.append("20,pop,alive,2")
    (d / "log.pipe").write_text("\n".join(log) + "\n")
    return d


def test_end_cells_from_log_pipe_checked_against_the_authors_start_cells(tmp_path):
    rec, x = convert(end_run(tmp_path / "run"), "EDQD-M1")
    # the start cells of generations 1 and 2 (2 robots each) recomputed equal the eog's cell_id
    assert x.start_cells_checked == 4
    # generation 2's end cells: robot 0 ratio 0 (bin 0), 251 / 900 x 14.5 = 4.04 (bin 4); robot 1 ratio 1/4
    # (3.625: bin 3), 31 / 500 x 14.5 = 0.90 (bin 0)
    np.testing.assert_array_equal(x.end_cell, [[0, 4], [3, 0]])
    np.testing.assert_array_equal(x.n_occ_end, [2, 2, 2])
    # the eog's own cells of generation 2 are the start cells: (0, 7) and (3, 0)
    np.testing.assert_array_equal(rec.eog_cell, [[0, 7], [3, 0]])
    write(rec, x, tmp_path / "out")
    assert arm_metrics([tmp_path / "out"]).loc[0, "n_occ_end"] == 2


def test_a_start_and_an_end_position_in_different_distance_bins(tmp_path):
    # robot 0, generation 1: start cell (10, 2) = 152 (the eog's, checked), end cell (10, 4)
    _, x = convert(end_run(tmp_path / "run", END_EOG[:4], END_LINES[:4]), "EDQD-M1")
    np.testing.assert_array_equal(x.end_cell, [[10, 4], [7, 0]])
    assert x.start_cells_checked == 2


@pytest.mark.parametrize(("change", "message"), [
    ("cell", r"generation 1, robot 0: its start cell recomputed is not the eog's cell_id"),
    ("norm", r"generation 2, robot 1: D from its start position is not the eog's dist_pot_max"),
    ("missing", r"robot 1, active in generation 1, has no line at its end boundary"),
    ("swap", r"log.pipe, line \d+: x_init, y_init differ from x_current"),
    ("twice", r"robot 0 has a second line at iteration 10"),
])
def test_end_cells_refuse_logs_that_do_not_hold_together(tmp_path, change, message):
    eog, lines = list(END_EOG), list(END_LINES)
    if change == "cell":
        eog[2] = (1, 0, 3, 1, 140, 700.0, 153)
    if change == "norm":
        eog[5] = (2, 1, 1, 3, 30, 901.0, 45)
    if change == "missing":
        lines.remove((20, 1, 900.0, 500.0, 0))
    if change == "twice":
        lines.append((10, 0, 500.0, 300.0, 11))
    d = end_run(tmp_path / "run", eog, lines, swap=change == "swap")
    with pytest.raises(AuthorsLogError, match=message):
        convert(d, "EDQD-M1")
