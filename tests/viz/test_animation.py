"""The animation of a lifetime (edqd.viz.animation, `edqd animate`): valid files, exact stepping."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from edqd import cli
from edqd._io import save_pickle
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.run import Run, RunFileError
from edqd.sim import SimConfig, Swarm
from edqd.viz import animation as anim
from edqd.viz.animation import animate, animate_run, behaviour_cells, frame_count
from edqd.viz.colours import cell_colours

from .._swarms import random_swarm

CONFIG_YAML = Path(__file__).resolve().parents[2] / "config.yaml"
TINY = SimConfig(n_robots=10, arena_radius=110.0, robot_init_area=(420, 420, 160, 160), token_counts=(15, 15),
                 token_init_size=(220, 220))
TINY_RUN = RunConfig(sim=TINY, evo=EvoConfig(dist_norm_radius=110.0), lifetime=12, generations=2)


def _gif(path: Path) -> Image.Image:
    im = Image.open(path)
    assert im.format == "GIF"
    return im


def _frames_rgb(path: Path) -> list[np.ndarray]:
    im = _gif(path)
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(np.asarray(im.convert("RGB")))
    return out


def _state(sw: Swarm) -> dict[str, np.ndarray]:
    return {f.name: getattr(sw.state, f.name).copy() for f in dataclasses.fields(sw.state)}


# --------------------------------------------------------------------------------------------------
# the file and the stepping
# --------------------------------------------------------------------------------------------------


def test_frame_count_is_the_first_state_then_one_per_every_iterations_and_the_last():
    assert frame_count(800, 4) == 201
    assert frame_count(799, 4) == 201  # a lifetime after its boundary: the last frame is its end
    assert frame_count(8, 4) == 3
    assert frame_count(9, 4) == 4
    assert frame_count(0, 4) == 1


@pytest.mark.parametrize(("iterations", "every"), [(10, 4), (8, 4), (3, 1)])
def test_gif_has_the_documented_frames_and_the_swarm_advanced_exactly(tmp_path, iterations, every):
    sw, twin = random_swarm(TINY, 0), random_swarm(TINY, 0)
    sw.step(5)
    twin.step(5)
    out = animate(sw, tmp_path / "sub" / "a.gif", iterations=iterations, every=every, dpi=40)
    assert out == tmp_path / "sub" / "a.gif"
    im = _gif(out)
    assert im.n_frames == frame_count(iterations, every) == 1 + -(-iterations // every)
    assert im.size == (round(anim._FIG_W * 40), round((anim._ARENA + 2 * anim._MARGIN) * 40))
    twin.step(iterations)  # drawing only reads: the same as stepping without it
    assert sw.iteration == twin.iteration == 5 + iterations
    for name, value in _state(twin).items():
        np.testing.assert_array_equal(getattr(sw.state, name), value, err_msg=name)


def test_frames_show_the_motion_and_the_same_run_gives_the_same_bytes(tmp_path):
    a = animate(random_swarm(TINY, 1), tmp_path / "a.gif", iterations=8, every=4, dpi=40, title="seed 1")
    b = animate(random_swarm(TINY, 1), tmp_path / "b.gif", iterations=8, every=4, dpi=40, title="seed 1")
    assert a.read_bytes() == b.read_bytes()
    frames = _frames_rgb(a)
    assert frames[0].std() > 20  # not blank
    assert all(np.any(f0 != f1) for f0, f1 in itertools.pairwise(frames))  # robots moved, text changed


def test_colouring_by_cell_with_inactive_robots_and_hidden_tokens(tmp_path):
    sw = random_swarm(TINY, 2)
    ev = Run(TINY_RUN, "EDQD-M3", 2).evolution
    sw.state.active[::3] = False
    sw.state.tvis[::4] = False
    calls = []

    def cell_of(s):
        calls.append(s.iteration)
        return behaviour_cells(ev)(s)

    animate(sw, tmp_path / "c.gif", iterations=6, every=3, cell_of=cell_of, dpi=40)
    assert calls == [0, 3, 6]  # once per frame, on the state drawn
    assert _gif(tmp_path / "c.gif").n_frames == 3


def test_robots_in_the_picture_take_the_colour_of_their_cell(tmp_path):
    """Standing robots whose cell changes between frames change colour, to the key's exact colour."""
    robots = [(440.0 + 30 * (k % 3), 460.0 + 30 * (k // 3), 0.0) for k in range(6)]
    cfg = SimConfig(n_robots=6, arena_radius=110.0, robot_init_area=(420, 420, 160, 160), token_counts=(0, 0),
                    token_init_size=(220, 220))
    sw = Swarm.scene(cfg, robots, np.zeros((0, 3)))  # zero genomes: the robots stand still
    a, b = (0, 14), (14, 14)

    def cell_of(s):
        return np.tile(a if s.iteration == 0 else b, (s.config.n_robots, 1))

    out = animate(sw, tmp_path / "cells.gif", iterations=2, every=2, cell_of=cell_of, dpi=60)
    first, last = _frames_rgb(out)
    arena = slice(0, round((2 * anim._MARGIN + anim._ARENA) * 60))  # the key on the right holds every colour

    def count(frame, cell):
        rgb = np.round(cell_colours()[cell] * 255).astype(np.uint8)
        return int(np.all(frame[:, arena] == rgb, axis=2).sum())

    assert count(first, a) > 6 * 10
    assert count(last, b) > 6 * 10
    assert count(first, b) < 6
    assert count(last, a) < 6


# --------------------------------------------------------------------------------------------------
# refusals
# --------------------------------------------------------------------------------------------------


def test_bad_arguments_are_refused_before_stepping(tmp_path, monkeypatch):
    sw = random_swarm(TINY, 0)
    with pytest.raises(ValueError, match="end in"):
        animate(sw, tmp_path / "a.png", iterations=2)
    for kw, match in (({"every": 0}, "every"), ({"iterations": -1}, "iterations"), ({"fps": 0}, "fps")):
        with pytest.raises(ValueError, match=match):
            animate(sw, tmp_path / "a.gif", **{"iterations": 2, **kw})
    monkeypatch.setattr(anim.animation.writers, "is_available", lambda name: False)
    with pytest.raises(ValueError, match="ffmpeg"):
        animate(sw, tmp_path / "a.mp4", iterations=2)
    assert sw.iteration == 0
    with pytest.raises(ValueError, match="shape"):
        animate(sw, tmp_path / "a.gif", iterations=2, cell_of=lambda s: np.zeros((3, 2), int))


@pytest.mark.skipif(not anim.animation.writers.is_available("ffmpeg"), reason="ffmpeg not installed")
def test_mp4_with_ffmpeg(tmp_path):
    out = animate(random_swarm(TINY, 0), tmp_path / "a.mp4", iterations=4, every=2, dpi=40)
    assert out.stat().st_size > 0


# --------------------------------------------------------------------------------------------------
# a run's lifetime
# --------------------------------------------------------------------------------------------------


def test_a_boundary_then_the_rest_equals_step_generation():
    """animate_run starts the animated lifetime with Run.boundary, then steps the swarm frame by frame."""
    a, b = Run(TINY_RUN, "EDQD-M3", 4), Run(TINY_RUN, "EDQD-M3", 4)
    for r in (a, b):
        r.step_generation()
        r.step_generation()
    a.step_generation()
    left = b.boundary()
    assert left == TINY_RUN.lifetime - 1
    b.swarm.step(left)
    assert (a.generation, a.swarm.iteration, a.history) == (b.generation, b.swarm.iteration, b.history)
    sa, sb = a.state_dict(), b.state_dict()
    # only step_generation reads the authors' eog cells (before the lifetime's last iteration); an animation
    # writes no run outputs. The elite map is updated by the boundary, on both paths.
    ea, eb = sa.pop("authors"), sb.pop("authors")
    np.testing.assert_equal(sa, sb)
    np.testing.assert_equal(ea["elite"], eb["elite"])
    np.testing.assert_equal(ea["elite_update_iteration"], eb["elite_update_iteration"])


def test_the_boundary_of_generation_0_is_none():
    r = Run(TINY_RUN, "EDQD-R", 0)
    assert r.boundary() == TINY_RUN.lifetime
    assert (r.generation, r.swarm.iteration, r.history) == (1, 0, [])


def test_animate_run_from_a_checkpoint_equals_running_there(tmp_path):
    r = Run(TINY_RUN, "EDQD-M3", 3)
    r.step_generation()
    r.step_generation()
    save_pickle(tmp_path / "checkpoint.pkl", r.state_dict())
    a = animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "a.gif", state=tmp_path / "checkpoint.pkl", every=3, dpi=40)
    b = animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "b.gif", generations=2, every=3, dpi=40)
    assert a.read_bytes() == b.read_bytes()
    assert _gif(a).n_frames == frame_count(TINY_RUN.lifetime - 1, 3)
    c = animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "c.gif", state=tmp_path / "checkpoint.pkl",
                    generations=3, every=3, dpi=40)
    assert _gif(c).n_frames == frame_count(TINY_RUN.lifetime - 1, 3)
    first = animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "g0.gif", generations=0, every=3, dpi=40)
    assert _gif(first).n_frames == frame_count(TINY_RUN.lifetime, 3)


def test_animate_run_refuses_a_checkpoint_of_another_run(tmp_path):
    r = Run(TINY_RUN, "EDQD-M3", 3)
    r.step_generation()
    save_pickle(tmp_path / "checkpoint.pkl", r.state_dict())
    with pytest.raises(ValueError, match="treatment EDQD-M3 seed 3"):
        animate_run(TINY_RUN, "EDQD-M3", 4, tmp_path / "a.gif", state=tmp_path / "checkpoint.pkl")
    other = dataclasses.replace(TINY_RUN, sim=dataclasses.replace(TINY, n_robots=8))
    with pytest.raises(ValueError, match="another config"):
        animate_run(other, "EDQD-M3", 3, tmp_path / "a.gif", state=tmp_path / "checkpoint.pkl")
    with pytest.raises(ValueError, match="already at generation 1"):
        animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "a.gif", state=tmp_path / "checkpoint.pkl", generations=0)
    (tmp_path / "bad.pkl").write_bytes(b"not a pickle")
    with pytest.raises(RunFileError, match=r"bad\.pkl"):
        animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "a.gif", state=tmp_path / "bad.pkl")
    with pytest.raises(FileNotFoundError, match=r"missing\.pkl"):
        animate_run(TINY_RUN, "EDQD-M3", 3, tmp_path / "a.gif", state=tmp_path / "missing.pkl")
    assert not (tmp_path / "a.gif").exists()


# --------------------------------------------------------------------------------------------------
# the command
# --------------------------------------------------------------------------------------------------


def test_cli_animate_writes_a_gif_with_the_smoke_preset(tmp_path, capsys):
    out, svg = tmp_path / "anim.gif", tmp_path / "anim.svg"
    rc = cli.main(["animate", "--config", str(CONFIG_YAML), "--preset", "smoke", "--treatment", "EDQD-M3", "--seed",
                   "0", "--out", str(out), "--generations", "1", "--every", "20", "--fps", "10", "--dpi", "40",
                   "--svg", str(svg)])
    assert rc == 0
    assert capsys.readouterr().out.strip() == str(out)
    im = _gif(out)
    assert im.n_frames == frame_count(200 - 1, 20)  # the smoke preset's lifetime is 200
    assert im.info["duration"] == 100
    _check_svg_holds(svg, out)


def _check_svg_holds(svg: Path, gif: Path) -> None:
    """The SVG is one image element of the GIF's pixel size whose data: URL decodes to the GIF's bytes."""
    import base64
    import xml.etree.ElementTree as ET

    root = ET.fromstring(svg.read_text())
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    (image,) = root.findall("{http://www.w3.org/2000/svg}image")
    w, h = _gif(gif).size
    assert (root.get("width"), root.get("height"), image.get("width"), image.get("height")) == (str(w), str(h)) * 2
    prefix = "data:image/gif;base64,"
    assert image.get("href").startswith(prefix)
    assert base64.b64decode(image.get("href")[len(prefix):]) == gif.read_bytes()


@pytest.mark.parametrize(("extra", "match"), [
    (["--treatment", "EDQD-X"], "treatment: got 'EDQD-X'"),
    (["--treatment", "EDQD-M3", "--seed", "-1"], "seed: got -1"),
    (["--treatment", "EDQD-M3", "--every", "0"], "every: got 0"),
    (["--treatment", "EDQD-M3", "--generations", "-2"], "generations: got -2"),
    (["--treatment", "EDQD-M3", "--out", "anim.png"], "end in"),
    (["--treatment", "EDQD-M3", "--state", "missing.pkl"], "missing.pkl"),
    (["--treatment", "EDQD-M3", "--out", "anim.mp4", "--svg", "anim.svg"], "--svg: needs --out to be a .gif"),
])
def test_cli_animate_refuses_bad_input_with_status_2(tmp_path, capsys, monkeypatch, extra, match):
    monkeypatch.chdir(tmp_path)
    rc = cli.main(["animate", "--config", str(CONFIG_YAML), "--preset", "smoke", *extra])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("edqd animate: error:")
    assert match in err
    assert not list(tmp_path.iterdir())
