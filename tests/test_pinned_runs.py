"""The bytes of a short run of every treatment, pinned: a change that moves any result shows here first.

Speed work on the kernels (issue 10) and refactors must keep every run byte-identical. Each case is the
smoke preset (20 robots, 8 generations of 200 iterations) of one treatment and seed 1, plus the radio's
disc mode (an ablation switch with its own contact path in the kernels) and the paper's swarm of 200 robots
for 4 short generations (many contacts per robot). Only a deliberate change of the results may change
these md5s; then update them here, say so in the commit, and rerun what docs/reproduction.md records.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from edqd.authors_record import AUTHORS_FILE, AUTHORS_HISTORY_FILE
from edqd.config import RunConfig, deep_merge, load_config
from edqd.run import HISTORY_FILE, RUN_FILE, run

CONFIG_YAML = Path(__file__).resolve().parents[1] / "config.yaml"

# (treatment, extra config) -> md5 of (run.npz, history.csv). history.csv as of fa3d2b9; run.npz since the map
# positions are kept in double (issue 15 item 5: the same decisions, so the same history.csv)
PINNED = {
    ("EDQD-R", ""): ("380fddc52d488e1a723ed481d11f4071", "e9fc9f3e9ca18ceb9c6b95ea1b876d97"),
    ("EDQD-M1", ""): ("d516fa15598932e5bc2de3690f379117", "06d7ffd9092f4030c1288069a9d99358"),
    ("EDQD-M2", ""): ("ce134474c3728956f6046e05863961d1", "9b5443fddb163cddffbd27f6e00679a0"),
    ("EDQD-M3", ""): ("82ad20257833ea795fc03790e5a15c7a", "68a54f1c922eb774d9b49459fd4e37c3"),
    ("mEDEA-fps", ""): ("4874f7078c5327b48eaf3eecf6336fce", "77cc260cedb676aa46fd138b07a89f67"),
    ("EDQD-M3", "disc"): ("5322977b32e7bc71fe5aada993be0871", "258e7d5bc5a0a2a41e9d0790e1fa85a5"),
    ("mEDEA-fps", "disc"): ("df8f65d540cd54c7ab57078fc6c75a3e", "be2360f3d4be8912933f55004521d6ad"),
    ("EDQD-M3", "paper-swarm"): ("57203ca2865a9e4256f3d5e5872bec90", "d30c8b7da15a64f5e34290a902fde62d"),
    ("mEDEA-fps", "paper-swarm"): ("5d094d9bcfdd9fb91d4f1a759fc98d8e", "db5a30d66d64eff976f386f08b25eb0b"),
}
# (treatment, extra config) -> md5 of (authors.npz, authors_history.csv), the authors' measurements (issue 33
# item 1, edqd.authors_record): new files beside the two above, which they leave unchanged
PINNED_AUTHORS = {
    ("EDQD-R", ""): ("c28d96ccae8ad221e69857b630059fd3", "a23512a3b653cfa8770967044c2b52f9"),
    ("EDQD-M1", ""): ("7c545dce417bb11c84fbd07f5db34c0f", "315c5b846e6193352e74015541f6571c"),
    ("EDQD-M2", ""): ("b6a18b6f19a60ea57f82ea6e68668646", "f99c46a764aba2fec398f0ff9c173d2f"),
    ("EDQD-M3", ""): ("a53ac803d559136ed551cbfb931b92d4", "a45cec8f3f01399c4e4b86367b3d4afb"),
    ("mEDEA-fps", ""): ("73c72a2ee493a9d8b8fca80cf15f5c9d", "8c39ed5253b1d0fe2d4aba1ec94b2237"),
    ("EDQD-M3", "disc"): ("e339249383108a23f62752ba7888b71c", "33e0c21089806bfaafdbb4e31ffec8f9"),
    ("mEDEA-fps", "disc"): ("a0bf6d4529dec9956f602e685cfef53f", "f9352aa657a19ce2f7ceab4e1f3fcd57"),
    ("EDQD-M3", "paper-swarm"): ("6b3cff6d5fd0526aad65f8296bae6165", "9bf5834d9572d6e53b182605c0c84ba6"),
    ("mEDEA-fps", "paper-swarm"): ("7165b006289477d91f6b17785ba44582", "4dd845f29321fa8ffd257b4ebf96a99e"),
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
    assert (md5(tmp_path / AUTHORS_FILE), md5(tmp_path / AUTHORS_HISTORY_FILE)) == PINNED_AUTHORS[name, extra]
