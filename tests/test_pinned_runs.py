"""The bytes of a short run of every treatment, pinned: a change that moves any result shows here first.

Speed work on the kernels (issue 10) and refactors must keep every run byte-identical. Each case is the
smoke preset (20 robots, 8 generations of 200 iterations) of one treatment and seed 1, plus the radio's
disc mode (an ablation switch with its own contact path in the kernels) and the paper's swarm of 200 robots
for 4 short generations (many contacts per robot). Only a deliberate change of the
results may change these md5s; then update them here and say so in the commit (docs/reproduction.md
says what such a change must rerun).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from edqd.config import RunConfig, deep_merge, load_config
from edqd.run import HISTORY_FILE, RUN_FILE, run

CONFIG_YAML = Path(__file__).resolve().parents[1] / "config.yaml"

# (treatment, extra config) -> md5 of (run.npz, history.csv)
PINNED = {
    ("EDQD-R", ""): ("c146417140c59e3eb226a1fe59ae1efa", "e9fc9f3e9ca18ceb9c6b95ea1b876d97"),
    ("EDQD-M1", ""): ("572cd2f04e851cd42d022c00e2a47142", "06d7ffd9092f4030c1288069a9d99358"),
    ("EDQD-M2", ""): ("e58ef891f995f46973a8c33cb3f85098", "9b5443fddb163cddffbd27f6e00679a0"),
    ("EDQD-M3", ""): ("d91565d3b45461f1bc1b7475cf4a464d", "68a54f1c922eb774d9b49459fd4e37c3"),
    ("mEDEA-fps", ""): ("e9b5259d75910d9a0a43845ec58c9774", "77cc260cedb676aa46fd138b07a89f67"),
    ("EDQD-M3", "disc"): ("a15c015476b9c7c2a1bad36c1224d257", "258e7d5bc5a0a2a41e9d0790e1fa85a5"),
    ("mEDEA-fps", "disc"): ("949bafe959de52991a4c0b287cf635ce", "be2360f3d4be8912933f55004521d6ad"),
    ("EDQD-M3", "paper-swarm"): ("bbdc6aa60bfa1fc5b1b8f5df88d9655c", "d30c8b7da15a64f5e34290a902fde62d"),
    ("mEDEA-fps", "paper-swarm"): ("b571f0802d50cf55f752d23e0fe2c031", "db5a30d66d64eff976f386f08b25eb0b"),
}
# extra: (preset, overrides); "paper-swarm" is the paper's arena and 200 robots for 4 short generations
EXTRA = {"": ("smoke", {}), "disc": ("smoke", {"sim": {"radio_mode": "disc"}}),
         "paper-swarm": (None, {"run": {"lifetime": 200, "generations": 4}})}


def md5(path: Path) -> str:
    return hashlib.md5(path.read_bytes()).hexdigest()


@pytest.mark.parametrize(("name", "extra"), list(PINNED), ids=[f"{t}{'-' + e if e else ''}" for t, e in PINNED])
def test_short_run_bytes_are_pinned(tmp_path, name, extra):
    preset, overrides = EXTRA[extra]
    cfg = RunConfig.from_dict(deep_merge(load_config(CONFIG_YAML, preset), overrides))
    run(cfg, name, 1, tmp_path)
    assert (md5(tmp_path / RUN_FILE), md5(tmp_path / HISTORY_FILE)) == PINNED[name, extra]
