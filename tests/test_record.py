"""The run record (edqd.record): run.npz's keys as one typed value, its writer, its reader and the map geometry."""

import dataclasses
import json

import numpy as np
import pytest

from edqd._io import npz_bytes, save_npz  # the writer under run.npz: its bytes, and hand-made damaged files
from edqd.record import RUN_KEYS, RunFileError, RunRecord, map_geometry, read_run

B, N, W = 4, 3, 5


def _record(bin_scale: float | None = 3.5, n_bins: int = B, treatment: str = "EDQD-R") -> RunRecord:
    rng = np.random.default_rng(1)
    lm = rng.random((N, n_bins, n_bins)).astype(np.float32)
    evo = {} if bin_scale is None else {"evo": {"n_bins": n_bins, "bin_scale": bin_scale}}
    return RunRecord(
        localmap_fitness=lm, localmap_position=np.zeros((N, n_bins, n_bins, 2), np.float32),
        active=np.array([True, False, True]), behaviour_position=rng.random((N, 2)),
        behaviour_cell=np.array([[0, 1], [2, 3], [1, 1]]), behaviour_fitness=rng.random(N),
        behaviour_tokens=np.ones((N, 2), np.int64), swarm_map_fitness=lm.max(axis=0),
        swarm_map_position=np.zeros((n_bins, n_bins, 2), np.float32),
        swarm_map_genome=np.zeros((n_bins, n_bins, W), np.float32),
        swarm_map_sigma=np.zeros((n_bins, n_bins), np.float32),
        swarm_map_robot=np.zeros((n_bins, n_bins), np.int32), swarm_map_birth=np.zeros((n_bins, n_bins), np.int32),
        genome=rng.random((N, W)).astype(np.float32), sigma=np.full(N, 0.1), treatment=treatment, seed=7,
        generations=3, config_json=json.dumps(evo, sort_keys=True))


def test_the_fields_are_the_keys_of_run_npz():
    assert RUN_KEYS == tuple(f.name for f in dataclasses.fields(RunRecord))
    assert set(_record().arrays()) == set(RUN_KEYS)


def test_written_and_read_back_it_is_the_same_record_and_the_same_bytes(tmp_path):
    rec = _record()
    rec.write(tmp_path / "run.npz")
    back = read_run(tmp_path / "run.npz")
    assert (back.treatment, back.seed, back.generations, back.config_json) == ("EDQD-R", 7, 3, rec.config_json)
    for k in RUN_KEYS:
        a, b = rec.arrays()[k], back.arrays()[k]
        assert a.dtype == b.dtype
        assert a.shape == b.shape
        np.testing.assert_array_equal(a, b)
    assert (tmp_path / "run.npz").read_bytes() == npz_bytes(back.arrays())
    # the scalars as 0-d arrays of the types `edqd run` has always written
    arrays = rec.arrays()
    assert arrays["treatment"].dtype.kind == "U"
    assert arrays["seed"].dtype == np.int64
    assert arrays["seed"].shape == arrays["generations"].shape == arrays["config_json"].shape == ()


def test_the_map_geometry_is_the_runs_own():
    rec = _record(bin_scale=4.0)
    assert (rec.n_robots, rec.n_bins, rec.bin_scale) == (N, B, 4.0)
    assert _record(bin_scale=None).bin_scale == 14.5  # a config without evo.bin_scale: the authors' value
    assert map_geometry([_record(), _record(treatment="mEDEA-fps")]) == (B, 3.5)
    with pytest.raises(ValueError, match="differ in geometry"):
        map_geometry([_record(bin_scale=3.5), _record(bin_scale=4.0)])
    with pytest.raises(ValueError, match="no runs"):
        map_geometry([])


def test_a_truncated_run_file_is_named(tmp_path):
    _record().write(tmp_path / "run.npz")
    bad = tmp_path / "bad" / "run.npz"
    bad.parent.mkdir()
    bad.write_bytes((tmp_path / "run.npz").read_bytes()[:200])
    with pytest.raises(RunFileError, match=r"bad/run\.npz: unreadable or truncated"):
        read_run(bad)
    with pytest.raises(RunFileError, match=r"nowhere/run\.npz: missing"):
        read_run(tmp_path / "nowhere" / "run.npz")


def test_a_run_file_without_a_key_is_named(tmp_path):
    arrays = _record().arrays()
    del arrays["behaviour_cell"]
    save_npz(tmp_path / "run.npz", arrays)
    with pytest.raises(RunFileError, match=r"run\.npz: lacks \['behaviour_cell'\]"):
        read_run(tmp_path / "run.npz")


@pytest.mark.parametrize(("key", "value", "match"), [
    ("active", np.ones(4, bool), r"active must have shape \(3,\), got \(4,\)"),
    ("swarm_map_fitness", np.zeros((5, 5), np.float32), r"swarm_map_fitness must have shape \(4, 4\)"),
    ("localmap_fitness", np.zeros((3, 4, 5), np.float32), r"localmap_fitness must have shape \(n_robots, n_bins"),
])
def test_a_run_file_with_inconsistent_shapes_is_named(tmp_path, key, value, match):
    arrays = _record().arrays()
    arrays[key] = value
    save_npz(tmp_path / "run.npz", arrays)
    with pytest.raises(RunFileError, match=match):
        read_run(tmp_path / "run.npz")
