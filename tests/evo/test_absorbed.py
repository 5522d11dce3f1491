"""EDQD-M2's MemoryMaps merge only what they have not absorbed (``boundary.Absorbed``): the same bytes.

The shortcut reads, for a (receiver, sender) pair merged before, only the sender's LocalMap cells written since
that merge. It is exact only if every write of a LocalMap is logged and a MemoryMap changes only by merges, so
these runs compare every output file with the shortcut on and off, under each switch that changes what a
MemoryMap merges or when a LocalMap is written.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from edqd.config import RunConfig, deep_merge, load_config
from edqd.evo import _evolution
from edqd.run import FINAL_STATE_FILE, HISTORY_FILE, RUN_FILE, Run, run

CONFIG_YAML = Path(__file__).resolve().parents[2] / "config.yaml"
# 16 generations: pairs meet again, and the shortcut reads only a few cells of most merges
SMOKE_LONGER = {"run": {"generations": 16, "checkpoint_every": 100}}


def _config(evo: dict) -> RunConfig:
    return RunConfig.from_dict(deep_merge(load_config(CONFIG_YAML, "smoke"), {**SMOKE_LONGER, "evo": evo}))


def _outputs(tmp_path: Path, name: str, treatment: str, cfg: RunConfig, skip: bool, monkeypatch) -> list[bytes]:
    monkeypatch.setattr(_evolution, "SKIP_ABSORBED", skip)
    out = tmp_path / name
    run(cfg, treatment, 3, out)
    return [(out / f).read_bytes() for f in (RUN_FILE, HISTORY_FILE, FINAL_STATE_FILE)]


@pytest.mark.parametrize(("treatment", "evo"), [
    ("EDQD-M2", {}),
    ("EDQD-M2", {"received_maps_live": False}),  # Q6: the senders' maps as copies taken after the inserts
    ("EDQD-M2", {"include_local_map_in_select": True}),  # Q15
    ("EDQD-M2", {"tie_break": "cell_centre", "merge_tie_break": False}),  # Q3, Q5: the paper's readings
    ("EDQD-M2", {"inactive_insert_into_localmap": False}),  # Q9: inactive robots do not insert
    ("EDQD-M2", {"memory_map_requires_contact": False}),  # Q14: a robot that heard nobody selects from its map
], ids=["M2", "M2-received-copies", "M2-include-local", "M2-paper-ties", "M2-no-inactive-insert",
        "M2-memory-without-contact"])
def test_skipping_absorbed_cells_gives_the_same_bytes(tmp_path, monkeypatch, treatment, evo):
    cfg = _config(evo)
    assert Run(cfg, treatment, 3).evolution.skip_absorbed
    on = _outputs(tmp_path, "on", treatment, cfg, True, monkeypatch)
    off = _outputs(tmp_path, "off", treatment, cfg, False, monkeypatch)
    assert on == off


def test_the_shortcut_is_used_only_where_it_is_exact_and_pays():
    """EDQD-M2 under the authors' merge; not with a merge epsilon (no longer an order of entries), not for the
    treatments without a persistent MemoryMap, not for EDQD-M3 (whose MemoryMaps write the LocalMaps; slower)."""
    assert Run(_config({}), "EDQD-M2", 0).evolution.skip_absorbed
    assert not Run(_config({"merge_fit_epsilon": 0.5}), "EDQD-M2", 0).evolution.skip_absorbed
    for name in ("EDQD-R", "EDQD-M1", "EDQD-M3", "mEDEA-fps"):
        assert not Run(_config({}), name, 0).evolution.skip_absorbed


def test_a_resumed_run_merges_every_cell_first_and_ends_the_same(tmp_path):
    """After a checkpoint's load the pair table is empty (``maps_written``): the next merges read every cell."""
    cfg = _config({})
    r = Run(cfg, "EDQD-M2", 3)
    for _ in range(6):
        r.step_generation()
    assert r.evolution._pairs[2][0] > 0  # pairs recorded
    state = r.state_dict()
    resumed = Run(cfg, "EDQD-M2", 3)
    resumed.load_state_dict(state)
    assert resumed.evolution._pairs[2][0] == 0
    for run_ in (r, resumed):
        for _ in range(4):
            run_.step_generation()
    assert resumed.history == r.history


@pytest.mark.parametrize("deploy_maps", ["library", "clear"])
def test_the_batterys_deployment_rewrites_the_maps_and_the_results_stay_the_same(tmp_path, monkeypatch, deploy_maps):
    """The deployment writes every LocalMap and MemoryMap after a selection (``Run.select_and_vary`` then calls
    ``maps_written``): the merges after it read every cell again."""
    from edqd.battery import battery_run
    from edqd.changes import change_named

    cfg = _config({})
    run(cfg, "EDQD-M2", 3, tmp_path / "run")
    files = []
    for skip in (True, False):
        monkeypatch.setattr(_evolution, "SKIP_ABSORBED", skip)
        out = tmp_path / f"battery-{skip}"
        battery_run(cfg, "EDQD-M2", 3, tmp_path / "run", out, change_named("relocate", {"relocate_min_radius": 0.7}),
                    6, deploy_maps=deploy_maps)
        files.append({p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.suffix == ".csv"})
    assert files[0]
    assert files[0] == files[1]


def test_a_selection_hook_that_writes_the_memory_maps_is_followed_by_full_merges(monkeypatch):
    """Any ``after_selection`` hook may write the maps: here it empties every MemoryMap (which merges alone never
    do), so the next merges must read every cell of the LocalMaps again to give the same results."""
    from edqd.maps import EMPTY

    def empty_memory(run_: Run) -> None:
        run_.evolution.memory.fitness[:] = EMPTY

    histories = []
    for skip in (True, False):
        monkeypatch.setattr(_evolution, "SKIP_ABSORBED", skip)
        r = Run(_config({}), "EDQD-M2", 3)
        for g in range(12):
            if g in (0, 1):
                r.step_generation()
                continue
            r.collect_and_insert()
            left = r.select_and_vary(empty_memory if g == 6 else None)
            r.swarm.step(left)
        histories.append(r.history)
    assert histories[0] == histories[1]
