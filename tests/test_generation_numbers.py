"""One generation number everywhere (docs/metrics.md, "Generation numbers"): a run of G generations is 0..G-1.

A tiny run's history.csv, its log, the animation of its final_state.npz, Fig. 3 and Fig. 5 drawn from its history,
and the report's captions rendered for its config must all name its final generation G-1 (issue 35, item 5).
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import jinja2
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from edqd.analysis import FIGURES, FigureData
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.maps import n_occ
from edqd.record import read_run
from edqd.run import FINAL_STATE_FILE, HISTORY_FILE, RUN_FILE, run
from edqd.sim import SimConfig
from edqd.viz import animation as anim

ROOT = Path(__file__).resolve().parents[1]
SIM = SimConfig(n_robots=6, token_counts=(4, 4), arena_radius=60.0, robot_init_area=(460, 460, 80, 80),
                token_init_size=(120, 120))
G, L = 3, 12
CONFIG = RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=60.0), lifetime=L, generations=G, log_every=1)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """One run of G generations: its directory and what it logged."""
    d = tmp_path_factory.mktemp("run")
    records: list[logging.LogRecord] = []
    handler = logging.Handler()
    handler.emit = records.append
    log = logging.getLogger("edqd.run")
    log.addHandler(handler)
    old = log.level
    log.setLevel(logging.INFO)
    try:
        run(CONFIG, "EDQD-M3", 0, d)
    finally:
        log.removeHandler(handler)
        log.setLevel(old)
    return d, [r.getMessage() for r in records]


def test_history_and_the_log_number_the_generations_0_to_g_minus_1(tiny_run):
    d, lines = tiny_run
    hist = pd.read_csv(d / HISTORY_FILE)
    assert hist["generation"].tolist() == list(range(G))
    progress = [m for m in lines if "generations run" in m]
    assert progress[-1].startswith(f"{G}/{G} generations run (0-{G - 1}); generation {G - 2} evaluated:")
    last = [m for m in lines if f"the last of generations 0-{G - 1}" in m]
    assert len(last) == 1, lines
    row = hist.iloc[-1]
    assert last[0].startswith(f"generation {G - 1} evaluated: active {int(row['active'])}, n_occ {int(row['n_occ'])},")
    rec = read_run(d / RUN_FILE)  # the final n_occ the log names is run.npz's, the one the analysis reads
    assert rec.generations == G
    assert n_occ(rec.behaviour_cell, rec.active, 15) == row["n_occ"]


def test_the_animation_of_the_final_state_is_generation_g_minus_1(tiny_run, tmp_path, monkeypatch):
    d, _ = tiny_run
    shown: list[str] = []
    real = anim._Frame.update

    def update(self, done, iterations):
        real(self, done, iterations)
        shown.append(self.info.get_text())

    monkeypatch.setattr(anim._Frame, "update", update)
    titles: list[str] = []
    real_animate = anim.animate
    monkeypatch.setattr(anim, "animate", lambda *a, **kw: titles.append(kw["title"]) or real_animate(*a, **kw))
    anim.animate_run(CONFIG, "EDQD-M3", 0, tmp_path / "a.gif", state=d / FINAL_STATE_FILE, every=5, dpi=20)
    first, last = (G - 1) * L, G * L - 1
    assert titles == [f"EDQD-M3, seed 0: the lifetime of generation {G - 1} of 0\u2013{G - 1} "
                      f"(iterations {first}\u2013{last})"]
    # frame counters: the last iteration run (the title's range) and k of the lifetime's L, its boundary the first
    assert shown[0].split("\n")[:2] == [str(first), f"1 / {L}"]
    assert shown[-1].split("\n")[:2] == [str(last), f"{L} / {L}"]
    shown.clear()
    titles.clear()
    anim.animate_run(CONFIG, "EDQD-M3", 0, tmp_path / "b.gif", every=5, dpi=20)  # no state: the last too
    assert f"generation {G - 1} of" in titles[0]
    assert (tmp_path / "a.gif").read_bytes() == (tmp_path / "b.gif").read_bytes()  # the same lifetime
    shown.clear()
    anim.animate_run(CONFIG, "EDQD-M3", 0, tmp_path / "c.gif", generations=0, every=5, dpi=20)
    assert shown[0].split("\n")[:2] == ["-", f"0 / {L}"]  # generation 0 has no boundary: nothing run yet
    assert shown[-1].split("\n")[:2] == [str(L - 1), f"{L} / {L}"]


def test_figures_3_and_5_name_the_final_generation_as_history_csv(tiny_run):
    d, _ = tiny_run
    hist = pd.read_csv(d / HISTORY_FILE).assign(treatment="EDQD-M3", seed=0)
    rec = read_run(d / RUN_FILE)
    metrics = pd.DataFrame([{"treatment": "EDQD-M3", "seed": 0, "generations": rec.generations, "n_robots": 6,
                             "n_occ": int(hist["n_occ"].iloc[-1]), "localmap_precision": 0.5,
                             "expressed_precision": np.nan, "swarm_map_precision": 0.5}])
    empty = np.full((1, 15, 15), -1.0, np.float32)
    data = FigureData(metrics=metrics, history=hist, maps={"treatment": np.array(["EDQD-M3"]), "seed": np.array([0]),
                      "expressed": empty, "swarm_map": empty}, treatments=("EDQD-M3",), drawn_seed=0,
                      smoothing_span=0.1)
    fig3, fig5 = FIGURES["n_occ_violin"](data), FIGURES["n_occ_generations"](data)
    try:
        assert f"n_occ at generation {G - 1}, the last of 0\u2013{G - 1}" in fig3.axes[0].get_xlabel()
        for ax in fig5.axes[:2]:
            assert ax.get_xlim()[1] == G - 1 == hist["generation"].max()
    finally:
        plt.close(fig3)
        plt.close(fig5)


@pytest.mark.parametrize("caption", ["n_occ_violin", "n_occ_generations", "animation"])
def test_captions_name_the_final_generation_g_minus_1(caption):
    text = (ROOT / "workflow" / "report" / f"{caption}.rst").read_text()
    snakemake = {"config": {"run": {"generations": 8}, "seeds": 2, "sim": {}, "analysis": {"drawn_seed": 0,
                                                                                          "smoothing_span": 0.1}},
                 "wildcards": {"treatment": "EDQD-M3"}}
    out = jinja2.Environment(undefined=jinja2.StrictUndefined).from_string(text).render(snakemake=snakemake)
    assert "generation 7, the last of 0 to 7" in out or "0 to 7 as history.csv" in out, out
    assert not re.search(r"generation 8\b", out), out
