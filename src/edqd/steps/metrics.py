"""`edqd metrics`: per-run metrics, the n_occ history and the maps of every run."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._common import out_names

OUT = {"runs": (".csv",), "n_occ_history": (".csv",), "maps": (".npz",), "localmaps": (".csv",)}


@dataclass(frozen=True)
class Settings:
    """None: the runs, their histories and the optimum say it all."""


def main(args: argparse.Namespace) -> int:
    """Write the files of ``--out`` that this step makes (runs.csv, n_occ_history.csv, maps.npz, localmaps.csv)."""
    from edqd._io import atomic_write_bytes, load_npz, save_npz
    from edqd.analysis._aggregate import metrics_tables

    out = out_names(args.out, OUT)
    opt = load_npz(args.optimum, ("fitness",))["fitness"]
    metrics, history, maps, localmaps = metrics_tables(args.runs, args.histories, opt)
    if "runs" in out:
        atomic_write_bytes(out["runs"], metrics.to_csv(index=False, float_format="%.10g").encode())
    if "n_occ_history" in out:
        atomic_write_bytes(out["n_occ_history"], history.to_csv(index=False, float_format="%.10g").encode())
    if "maps" in out:
        save_npz(out["maps"], maps)
    if "localmaps" in out:
        atomic_write_bytes(out["localmaps"], localmaps.to_csv(index=False, float_format="%.10g").encode())
    return 0
