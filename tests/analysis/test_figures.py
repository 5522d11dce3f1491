"""The paper's figures: every figure in both formats, on typical and degenerate data; colours; bin edges."""

import numpy as np
import pandas as pd
import pytest
from matplotlib import image

from edqd.analysis import (
    EMPTY,
    FIGURES,
    TREATMENT_COLOURS,
    TREATMENTS,
    FigureData,
    bin_edges,
    colour,
    figure_name,
    fitness_scale,
    write_figures,
)


def figure_data(treatments=TREATMENTS, seeds=4, generations=20, constant=False, drawn_seed=0) -> FigureData:
    rng = np.random.default_rng(1)
    rows, hist, expressed, swarm, names, seed_ids = [], [], [], [], [], []
    for t in treatments:
        edqd = t.startswith("EDQD")
        for s in range(seeds):
            n_occ = 40 if constant else int(rng.integers(30, 60))
            lp = 0.5 if constant else float(rng.uniform(0.3, 0.9))
            rows.append({"treatment": t, "seed": s, "generations": generations, "n_robots": 200, "n_occ": n_occ,
                         "localmap_precision": lp if edqd else np.nan, "expressed_precision": np.nan if edqd else lp,
                         "swarm_map_precision": lp if edqd else np.nan})
            for g in range(generations):
                hist.append({"treatment": t, "seed": s, "generation": g, "n_occ": n_occ + (0 if constant else g)})
            m = np.full((15, 15), EMPTY, np.float32)
            m.flat[rng.choice(225, 30, replace=False)] = rng.integers(0, 12, 30)
            expressed.append(m)
            swarm.append(np.maximum(m, 1.0) if edqd else np.full((15, 15), EMPTY, np.float32))
            names.append(t)
            seed_ids.append(s)
    maps = {"treatment": np.array(names), "seed": np.array(seed_ids), "expressed": np.stack(expressed),
            "swarm_map": np.stack(swarm)}
    return FigureData(metrics=pd.DataFrame(rows), history=pd.DataFrame(hist), maps=maps,
                      treatments=tuple(treatments), drawn_seed=drawn_seed, smoothing_span=0.1)


def all_files(tmp_path):
    return [tmp_path / f"{name}{ext}" for name in FIGURES for ext in (".png", ".pdf")]


def test_every_figure_in_both_formats(tmp_path):
    paths = all_files(tmp_path)
    write_figures(figure_data(), paths, dpi=60)
    for p in paths:
        assert p.stat().st_size > 1000, p.name
        if p.suffix == ".png":
            assert image.imread(p).ndim == 3
        else:
            assert p.read_bytes().startswith(b"%PDF")
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary file is left behind


@pytest.mark.parametrize("case", ["one seed", "constant values", "no baseline", "no EDQD pair", "drawn run missing"])
def test_degenerate_data_draws_without_error(tmp_path, case):
    data = {
        "one seed": lambda: figure_data(seeds=1, generations=1),
        "constant values": lambda: figure_data(constant=True),
        "no baseline": lambda: figure_data(treatments=("EDQD-R", "EDQD-M3")),
        "no EDQD pair": lambda: figure_data(treatments=("EDQD-M2", "mEDEA-fps")),
        "drawn run missing": lambda: figure_data(seeds=2, drawn_seed=5),
    }[case]()
    write_figures(data, [tmp_path / f"{name}.png" for name in FIGURES], dpi=50)
    assert len(list(tmp_path.glob("*.png"))) == len(FIGURES)


def test_same_data_same_pdf_bytes(tmp_path):
    data = figure_data(seeds=3, generations=5)
    write_figures(data, [tmp_path / "a" / "n_occ_violin.pdf"], dpi=50)
    write_figures(data, [tmp_path / "b" / "n_occ_violin.pdf"], dpi=50)
    assert (tmp_path / "a" / "n_occ_violin.pdf").read_bytes() == (tmp_path / "b" / "n_occ_violin.pdf").read_bytes()


def test_one_distinct_colour_per_treatment():
    assert set(TREATMENT_COLOURS) == set(TREATMENTS)
    assert len(set(TREATMENT_COLOURS.values())) == len(TREATMENTS)
    assert colour("EDQD-R") == TREATMENT_COLOURS["EDQD-R"]
    assert colour("another") not in TREATMENT_COLOURS.values()


def test_bin_edges_follow_the_authors_scale():
    e = bin_edges(15, 14.5)
    assert e.shape == (16,)
    assert e[1] == pytest.approx(1 / 14.5)
    assert e[14] == pytest.approx(14 / 14.5)
    assert e[15] == 1.0  # the last bin is half as wide (Q19)
    np.testing.assert_allclose(bin_edges(15, 15.0), np.arange(16) / 15)


@pytest.mark.parametrize(("name", "message"), [("n_occ_violin.svg", "format '.svg' not allowed"),
                                                ("figure1.png", "unknown figure 'figure1'")])
def test_figure_name_errors(name, message):
    with pytest.raises(ValueError, match=message):
        figure_name(name)


def test_fitness_scale_clips_an_outlier_at_the_percentile_and_keeps_the_maximum():
    a = np.full((15, 15), EMPTY)
    a[:10, :10] = np.arange(100, dtype=np.float64).reshape(10, 10)  # fitness 0..99
    b = np.full((15, 15), EMPTY)
    b[0, 0] = 1000.0  # one outstanding cell in another map
    values = np.concatenate([np.arange(100.0), [1000.0]])
    top, largest = fitness_scale([a, None, b], percentile=95)
    assert top == pytest.approx(np.percentile(values, 95))
    assert top < 100 < largest == 1000.0
    assert fitness_scale([a], percentile=100) == (99.0, 99.0)  # nothing clipped at the 100th


@pytest.mark.parametrize("maps", [[], [None], [np.full((15, 15), EMPTY)]])
def test_fitness_scale_of_no_filled_cell_is_a_unit_scale(maps):
    assert fitness_scale(maps) == (1.0, 1.0)
