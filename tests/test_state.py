"""edqd._state, the run state's file format (issue 37): an .npz with a JSON header, never a pickle.

Any nested dict of arrays goes in and comes back with its types (a new key of ``Run.state_dict`` needs no code
here), the same state gives the same bytes, the header says the format and its version, and what is not a run
state of this format is refused naming the file.
"""

from __future__ import annotations

import json
import pickle
import zipfile

import numpy as np
import pytest

from edqd._io import RunFileError
from edqd._state import (
    STATE_FORMAT,
    STATE_FORMAT_VERSION,
    StateFormatError,
    load_state_file,
    read_header,
    save_state,
    state_bytes,
)


def _state() -> dict:
    rng = np.random.default_rng(0)
    return {
        "seed": 3, "name": "EDQD-M2", "flag": True, "none": None, "big": 2**127 + 5, "neg": -(2**70),
        "x": 0.1, "nan": float("nan"), "inf": float("-inf"),
        "np_int": np.int64(7), "np_float": np.float32(1.5), "np_bool": np.bool_(True), "np_uint": np.uint64(2**64 - 1),
        "sim": {"opos": rng.random((5, 2)), "active": np.array([True, False]), "order": np.arange(4, dtype=np.int64)},
        "rng": np.random.Generator(np.random.PCG64(1)).bit_generator.state,
        "history": [{"generation": 0, "mean_fitness": float("nan"), "n": np.int64(2)}, {"generation": 1}],
        "pair": (1, "a", np.zeros(2)),
        "empty": np.zeros((0, 133), np.uint32),
        "fortran": np.asfortranarray(rng.random((3, 4))),
        "scalar_array": np.array(2.5),
        "text": np.array("config"),
        "new_key": {"deep": {"er": [np.ones(3, np.float32), {"a": np.eye(2)}]}},  # e.g. a key added later
    }


def _same(a, b) -> None:
    assert type(a) is type(b), (a, b)
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype
        assert a.shape == b.shape
        np.testing.assert_array_equal(a, b)
    elif isinstance(a, dict):
        assert list(sorted(a)) == list(sorted(b))
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, list | tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b)
    else:
        assert a == b


def test_a_state_round_trips_with_its_types_and_the_same_bytes(tmp_path):
    state = _state()
    save_state(tmp_path / "s.npz", state)
    back = load_state_file(tmp_path / "s.npz")
    _same(state, back)
    assert state_bytes(back) == (tmp_path / "s.npz").read_bytes()  # a resumed run writes what it read
    assert state_bytes(dict(reversed(list(state.items())))) == state_bytes(state)  # key order does not matter


def test_the_file_is_an_npz_of_arrays_and_a_json_header_with_the_format_version(tmp_path):
    save_state(tmp_path / "s.npz", _state())
    with zipfile.ZipFile(tmp_path / "s.npz") as zf:
        names = sorted(zf.namelist())
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
    assert "__header__.npy" in names
    assert "sim/opos.npy" in names
    assert "new_key/deep/er/1/a.npy" in names
    with np.load(tmp_path / "s.npz", allow_pickle=False) as z:  # plain NumPy reads it, without pickle
        header = json.loads(z["__header__"].tobytes())
    assert (header["format"], header["format_version"]) == (STATE_FORMAT, STATE_FORMAT_VERSION) == ("edqd-run-state", 1)
    assert header["state"]["big"] == 2**127 + 5
    assert header["state"]["sim"]["opos"] == {"__edqd__": "array", "member": "sim/opos"}
    assert read_header(tmp_path / "s.npz")["seed"] == 3


@pytest.mark.parametrize(("value", "match"), [
    ({1: 2}, r"run state: / has the key 1, allowed: strings"),
    ({"a": {"__edqd__": 1}}, r"run state: a has the key '__edqd__'"),
    ({"a": np.array([object()], dtype=object)}, r"run state: a is an array of Python objects"),
    ({"a": {1, 2}}, r"run state: a is a set, allowed: arrays"),
    ({"a/b": np.zeros(1), "a": {"b": np.zeros(1)}}, r"two arrays at the path 'a/b'"),
])
def test_what_the_format_cannot_hold_is_refused_naming_the_path(value, match):
    with pytest.raises(StateFormatError, match=match):
        state_bytes(value)


def test_a_pickle_is_refused_without_being_unpickled(tmp_path):
    class Boom:
        def __reduce__(self):
            return (exec, ("raise SystemExit('unpickled!')",))

    (tmp_path / "checkpoint.pkl").write_bytes(pickle.dumps(Boom()))
    for f in (read_header, load_state_file):
        with pytest.raises(RunFileError, match=r"checkpoint\.pkl: a pickled run state of an edqd before issue 37, no "
                                               r"longer read .*checkpoint\.npz"):
            f(tmp_path / "checkpoint.pkl")


def test_another_format_or_version_or_a_damaged_header_is_refused(tmp_path):
    def write(path, header: bytes, extra=None):
        from edqd._io import npz_bytes

        path.write_bytes(npz_bytes({"__header__": np.frombuffer(header, np.uint8), **(extra or {})}))

    write(tmp_path / "v2.npz", json.dumps({"format": STATE_FORMAT, "format_version": 2, "state": {}}).encode())
    with pytest.raises(RunFileError, match=r"v2\.npz: a run state of format version 2, this edqd reads version 1"):
        load_state_file(tmp_path / "v2.npz")
    write(tmp_path / "other.npz", json.dumps({"format": "x", "state": {}}).encode())
    with pytest.raises(RunFileError, match=r"other\.npz: not a run state of `edqd run` \(its __header__ says format"):
        load_state_file(tmp_path / "other.npz")
    write(tmp_path / "junk.npz", b"{not json")
    with pytest.raises(RunFileError, match=r"junk\.npz: its __header__ is not JSON"):
        load_state_file(tmp_path / "junk.npz")
    head = {"format": STATE_FORMAT, "format_version": 1, "state": {"a": {"__edqd__": "array", "member": "b"}}}
    write(tmp_path / "lacks.npz", json.dumps(head).encode())
    with pytest.raises(RunFileError, match=r"lacks\.npz: its header names the array 'b', which it lacks"):
        load_state_file(tmp_path / "lacks.npz")
    write(tmp_path / "deep.npz", b'{"format": "edqd-run-state", "format_version": 1, "state": ' + b"[" * 100_000
          + b"]" * 100_000 + b"}")
    with pytest.raises(RunFileError, match=r"deep\.npz: "):
        load_state_file(tmp_path / "deep.npz")
    np.savez(tmp_path / "plain.npz", a=np.zeros(2))
    with pytest.raises(RunFileError, match=r"plain\.npz: not a run state of `edqd run` \(it has no __header__"):
        load_state_file(tmp_path / "plain.npz")
    with pytest.raises(FileNotFoundError):
        load_state_file(tmp_path / "missing.npz")
