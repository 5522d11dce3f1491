"""Pictures of the arena (edqd.viz.arena.snapshot): valid files of the expected size, in every mode."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest

from edqd.sim import SimConfig, Swarm
from edqd.viz.arena import snapshot

from .._swarms import random_swarm

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def swarm() -> Swarm:
    sw = random_swarm(SimConfig(n_robots=20), 0)
    sw.step(50)
    return sw


def _assert_png(path, dpi: int) -> None:
    assert path.is_file()
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    img = mpimg.imread(path)
    side = round(6.8 * dpi)  # a 6.8-inch square figure
    assert img.ndim == 3
    assert abs(img.shape[0] - side) <= 1
    assert abs(img.shape[1] - side) <= 1
    assert img.std() > 0.05  # not a blank picture


def test_png_of_the_whole_arena(swarm, tmp_path):
    out = snapshot(swarm, tmp_path / "arena.png", dpi=60)
    assert out == tmp_path / "arena.png"
    _assert_png(out, 60)


def test_png_with_rays_zoom_and_title(swarm, tmp_path):
    x, y = swarm.robot_pos[0]
    out = snapshot(swarm, str(tmp_path / "sub" / "rays.png"), rays=True, zoom=(x, y, 30.0), title="robot 0",
                   dpi=50)
    _assert_png(out, 50)


def test_inactive_robots_and_hidden_tokens_are_drawn_without_error(swarm, tmp_path):
    st = swarm.state
    active, tvis = st.active.copy(), st.tvis.copy()
    try:
        st.active[::2] = False
        st.tvis[::3] = False
        _assert_png(snapshot(swarm, tmp_path / "grey.png", rays=True, dpi=40), 40)
    finally:
        st.active[:], st.tvis[:] = active, tvis


def test_drawing_does_not_change_the_swarm(swarm, tmp_path):
    before = swarm.state.opos.copy(), swarm.state.heading.copy(), swarm.state.sdist.copy()
    snapshot(swarm, tmp_path / "a.png", rays=True, dpi=30)
    after = swarm.state.opos, swarm.state.heading, swarm.state.sdist
    for b, a in zip(before, after, strict=True):
        np.testing.assert_array_equal(b, a)


def test_pdf_by_suffix(swarm, tmp_path):
    out = snapshot(swarm, tmp_path / "arena.pdf", rays=True)
    assert out.read_bytes()[:5] == b"%PDF-"


def test_bad_suffix_and_zoom_are_refused(swarm, tmp_path):
    with pytest.raises(ValueError, match=r"suffix|end in"):
        snapshot(swarm, tmp_path / "arena.jpg")
    with pytest.raises(ValueError, match="half-width"):
        snapshot(swarm, tmp_path / "arena.png", zoom=(500.0, 500.0, 0.0))
