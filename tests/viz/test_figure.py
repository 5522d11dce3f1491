"""The figure writer (edqd.viz.figure): atomic, and the same picture gives the same bytes."""

from __future__ import annotations

import time

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from edqd.viz.figure import save_figure, save_figures


def _figure() -> Figure:
    fig = Figure(figsize=(2, 1.5))
    FigureCanvasAgg(fig)
    fig.add_subplot().plot([0, 1, 3], [1, 0, 2])
    return fig


@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_the_same_figure_twice_gives_the_same_bytes_and_no_temporary_file(tmp_path, suffix):
    a, b = tmp_path / f"a{suffix}", tmp_path / "sub" / f"b{suffix}"
    save_figure(_figure(), a, 50)
    time.sleep(1.1)  # a date in the file would now differ
    save_figure(_figure(), b, 50)
    assert a.read_bytes() == b.read_bytes()
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == [a.name, b.name]
    if suffix == ".png":
        assert b"Software" not in a.read_bytes()  # no software tag, whose version would change the bytes


def test_the_format_follows_the_suffix(tmp_path):
    save_figure(_figure(), tmp_path / "a.png", 50)
    save_figure(_figure(), tmp_path / "a.pdf", 50)
    save_figure(_figure(), tmp_path / "a.svg", 50)
    assert (tmp_path / "a.png").read_bytes().startswith(b"\x89PNG")
    assert (tmp_path / "a.pdf").read_bytes().startswith(b"%PDF")
    assert b"<svg" in (tmp_path / "a.svg").read_bytes()


def test_save_figures_draws_each_file_afresh_so_a_file_does_not_depend_on_the_others_asked_for(tmp_path):
    import matplotlib.pyplot as plt

    drawn = []

    def draw(stem: str) -> Figure:
        drawn.append(stem)
        fig, ax = plt.subplots(figsize=(2, 1.5), layout="constrained")
        ax.plot([0, 1, 3], [1, 0, 2], label=stem)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        return fig

    style = {"savefig.bbox": "tight"}
    open_before = set(plt.get_fignums())
    save_figures([tmp_path / "both" / "f.png", tmp_path / "both" / "f.pdf"], draw, 50, style)
    save_figures([tmp_path / "alone" / "f.pdf"], draw, 50, style)
    assert drawn == ["f", "f", "f"]
    assert (tmp_path / "both" / "f.pdf").read_bytes() == (tmp_path / "alone" / "f.pdf").read_bytes()
    assert set(plt.get_fignums()) == open_before  # every figure closed
