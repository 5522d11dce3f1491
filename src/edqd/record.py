"""One run's record: the arrays of run.npz as one typed value, with its one writer and its one reader.

``edqd run`` writes a :class:`RunRecord` (``edqd.run.write_outputs``); the analysis, the battery
of changed worlds and anything else that reads a finished run reads it with :func:`read_run`, so the keys, their
shapes and the map geometry are stated once, here (README, "One run"). The map's geometry is the run's
own: ``n_bins`` from its arrays, ``bin_scale`` from the config it was run with (``config_json``), so a
figure drawn from runs draws their bins, whatever config the drawing step is given.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from edqd._io import RunFileError, atomic_write_bytes, load_npz, save_npz

RUN_FILE = "run.npz"
RECORD_FILE = "run.json"
"""Beside run.npz: what a finished run's history.csv must be (rows, sha256), so that a damaged one is found."""
RECORD_FORMAT = "edqd-run-record"
RECORD_FORMAT_VERSION = 1

BIN_SCALE_DEFAULT = 14.5
"""``evo.bin_scale`` of a config that does not name it (the authors' value, quirk Q19)."""


@dataclass(frozen=True, eq=False)
class RunRecord:
    """A finished run as run.npz holds it: one field per key (R robots, B bins per feature, W weights).

    Attributes:
        localmap_fitness: (R, B, B) float32, every robot's final LocalMap (EMPTY where no entry).
        localmap_position: (R, B, B, 2) float64, the scaled features of each entry (as the maps keep them).
        active: (R,) bool, robots active in the final lifetime.
        behaviour_position: (R, 2) float64, the features the final lifetime expressed.
        behaviour_cell: (R, 2) int64, their cell.
        behaviour_fitness: (R,) float64, the final lifetime's fitness.
        behaviour_tokens: (R, 2) int64, tokens collected per group in it.
        swarm_map_fitness, swarm_map_position, swarm_map_genome, swarm_map_sigma, swarm_map_robot,
            swarm_map_birth: the swarm-map (``edqd.maps.swarm_map``: the LocalMaps merged under the run's
            elite rule; by default the best entry of any LocalMap per cell), (B, B, ...).
        genome: (R, W) float32, the genomes the final lifetime ran.
        sigma: (R,) their mutation step sizes.
        treatment: EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps.
        seed: the run's seed.
        generations: generations run.
        config_json: the config that determined the run (``RunConfig.simulation_dict``), sorted JSON.
    """

    localmap_fitness: np.ndarray
    localmap_position: np.ndarray
    active: np.ndarray
    behaviour_position: np.ndarray
    behaviour_cell: np.ndarray
    behaviour_fitness: np.ndarray
    behaviour_tokens: np.ndarray
    swarm_map_fitness: np.ndarray
    swarm_map_position: np.ndarray
    swarm_map_genome: np.ndarray
    swarm_map_sigma: np.ndarray
    swarm_map_robot: np.ndarray
    swarm_map_birth: np.ndarray
    genome: np.ndarray
    sigma: np.ndarray
    treatment: str
    seed: int
    generations: int
    config_json: str

    # ------------------------------------------------------------------ the map's geometry, the run's own
    @property
    def n_robots(self) -> int:
        """The swarm's size, from the LocalMaps (one per robot)."""
        return int(self.localmap_fitness.shape[0])

    @property
    def n_bins(self) -> int:
        """Bins per behaviour feature, from the maps' shape (what the run's maps were built with)."""
        return int(self.localmap_fitness.shape[-1])

    @cached_property
    def config(self) -> dict[str, Any]:
        """The config the run was made with, as ``config_json`` holds it."""
        return json.loads(self.config_json)

    @property
    def bin_scale(self) -> float:
        """The features' scale (``evo.bin_scale``, 14.5 or 15) the run binned its behaviours with."""
        return float(self.config.get("evo", {}).get("bin_scale", BIN_SCALE_DEFAULT))

    # ------------------------------------------------------------------ to and from run.npz
    def arrays(self) -> dict[str, np.ndarray]:
        """Key -> array, exactly as run.npz stores them (the scalars as 0-d arrays)."""
        return {f.name: np.array(getattr(self, f.name)) if f.name in _SCALARS else getattr(self, f.name)
                for f in fields(self)}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], path: Path | str = RUN_FILE) -> RunRecord:
        """The record of run.npz's arrays, their shapes checked against each other.

        Raises:
            RunFileError: naming ``path``, for a missing key or arrays that disagree in shape.
        """
        missing = [k for k in RUN_KEYS if k not in arrays]
        if missing:
            raise RunFileError(f"{path}: lacks {missing}; rerun the job that writes it")
        lm = arrays["localmap_fitness"]
        if lm.ndim != 3 or lm.shape[1] != lm.shape[2]:
            raise RunFileError(f"{path}: localmap_fitness must have shape (n_robots, n_bins, n_bins), got {lm.shape}")
        n, b = lm.shape[0], lm.shape[1]
        expect = {"active": (n,), "behaviour_cell": (n, 2), "behaviour_fitness": (n,), "swarm_map_fitness": (b, b)}
        for key, shape in expect.items():
            if arrays[key].shape != shape:
                raise RunFileError(f"{path}: {key} must have shape {shape}, got {arrays[key].shape}")
        return cls(**{k: arrays[k] for k in RUN_KEYS if k not in _SCALARS},
                   treatment=str(arrays["treatment"]), seed=int(arrays["seed"]),
                   generations=int(arrays["generations"]), config_json=str(arrays["config_json"]))

    def write(self, path: Path | str) -> None:
        """Write run.npz atomically, with fixed timestamps and key order: the same record, the same bytes."""
        save_npz(path, self.arrays())


RUN_KEYS: tuple[str, ...] = tuple(f.name for f in fields(RunRecord))
"""The keys of run.npz, in the record's order."""

_SCALARS = frozenset({"treatment", "seed", "generations", "config_json"})


def read_run(path: Path | str) -> RunRecord:
    """A finished run's record; a RunFileError names the file if it is missing, truncated or incomplete."""
    return RunRecord.from_arrays(load_npz(path, RUN_KEYS), path)


def history_record(history: bytes, treatment: str, seed: int, digest: str, generations: int) -> dict[str, Any]:
    """The record of a finished run (run.json): whose it is and its history.csv's data rows and sha256."""
    return {"format": RECORD_FORMAT, "format_version": RECORD_FORMAT_VERSION, "treatment": treatment, "seed": seed,
            "config_digest": digest, "generations": generations,
            "history": {"file": "history.csv", "rows": _rows(history), "sha256": hashlib.sha256(history).hexdigest()}}


def _rows(text: bytes) -> int:
    return max(text.count(b"\n") - 1, 0)  # the header is not a row


def write_record(path: Path | str, record: dict[str, Any]) -> None:
    """run.json, atomically; sorted keys, no time: the same run, the same bytes."""
    atomic_write_bytes(path, (json.dumps(record, indent=1, sort_keys=True) + "\n").encode())


def read_history_bytes(path: Path | str) -> bytes:
    """A finished run's history.csv, checked against the run.json beside it (rows and sha256) before it is used.

    Every reader of a history.csv reads it through this, so that a truncated or damaged history never passes
    as a complete run (issue 37).

    Raises:
        RunFileError: naming the file: missing, no run.json beside it, or not what run.json records.
    """
    path = Path(path)
    rec_path = path.parent / RECORD_FILE
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing") from None
    try:
        rec = json.loads(rec_path.read_text()[: 1 << 20])
        want = rec["history"]
        rows, sha = int(want["rows"]), str(want["sha256"])
        if rec.get("format") != RECORD_FORMAT:
            raise ValueError(f"format {rec.get('format')!r}")
    except FileNotFoundError:
        raise RunFileError(f"{path}: no {RECORD_FILE} beside it records its rows and hash (a run of an older edqd, "
                           f"or one not finished): rerun the run (`edqd run`) that writes it") from None
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise RunFileError(f"{rec_path}: not a run record of `edqd run` ({type(e).__name__}: {e}); rerun the run "
                           "that writes it") from None
    got_rows, got_sha = _rows(data), hashlib.sha256(data).hexdigest()
    if (got_rows, got_sha) != (rows, sha):
        raise RunFileError(f"{path}: damaged: {got_rows} rows, sha256 {got_sha[:12]}..., but {RECORD_FILE} records "
                           f"{rows} rows, sha256 {sha[:12]}...: remove {RUN_FILE} beside it and rerun the run")
    return data


def check_history(path: Path | str) -> None:
    """Raise RunFileError unless ``path`` is the history.csv its run.json records (``read_history_bytes``)."""
    read_history_bytes(path)


def map_geometry(records: list[RunRecord] | tuple[RunRecord, ...]) -> tuple[int, float]:
    """``(n_bins, bin_scale)`` that every one of ``records`` shares: the maps a figure of them draws.

    Raises:
        ValueError: no record is given, or two runs were binned differently.
    """
    if not records:
        raise ValueError("runs: no runs given")
    geometry = {(r.n_bins, r.bin_scale) for r in records}
    if len(geometry) > 1:
        raise ValueError(f"runs: their maps differ in geometry (n_bins, bin_scale): {sorted(geometry)}")
    return geometry.pop()


__all__ = ["RECORD_FILE", "RUN_FILE", "RUN_KEYS", "RunFileError", "RunRecord", "check_history", "history_record",
           "map_geometry", "read_history_bytes", "read_run", "write_record"]
