"""`edqd figures`: the paper's figures (PNG, PDF), the map geometry read from the runs."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import FigureSettings, read_csv


@dataclass(frozen=True)
class Settings(FigureSettings):
    """The treatments, the drawn run, the n_occ curves' smoothing and the PNGs' resolution."""


def main(args: argparse.Namespace) -> int:
    """Draw each figure of ``--out`` from the metrics, the n_occ history, the maps and the runs' geometry."""
    from edqd._io import load_npz
    from edqd.analysis._figures import FigureData, figure_name, write_figures
    from edqd.record import map_geometry, read_run

    s = Settings.from_json(args.config_json)
    for p in args.out:
        figure_name(p)  # check every name before drawing anything
    maps = load_npz(args.maps, ("treatment", "seed", "expressed", "swarm_map"))
    n_bins, bin_scale = map_geometry([read_run(p) for p in args.runs])  # the runs' bins, not the config's
    data = FigureData(metrics=read_csv(args.metrics, "metrics"), history=read_csv(args.history, "history"),
                      maps=maps, treatments=s.treatments, drawn_seed=s.drawn_seed,
                      smoothing_span=s.smoothing_span, n_bins=n_bins, bin_scale=bin_scale)
    write_figures(data, args.out, dpi=s.dpi)
    return 0
