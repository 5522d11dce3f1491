"""`edqd battery-analyse`: metrics, statistics, verdicts and summary of the battery."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from edqd.steps._analysis import BatterySettings, read_experiments
from edqd.steps._common import out_names

TABLES = ("metrics", "curves", "references", "stats", "deploy", "cells")


@dataclass(frozen=True)
class Settings(BatterySettings):
    """The recovery's measures and the reference's window; ``changes`` (their order) is read as given."""


def main(args: argparse.Namespace) -> int:
    """Write each file of ``--out``: the tables (CSV), the tests and the summary with its verdicts (HTML)."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._battery import (
        battery_stats,
        cell_table,
        collect,
        deploy_tests,
        stats_html,
        summary_html,
    )

    s = Settings.from_json(args.config_json)
    out = out_names(args.out, {k: (".csv",) for k in TABLES} | {"summary": (".html",), "tests": (".html",)})
    jobs = [(meta["treatment"], meta["seed"], meta, Path(meta["run_dir"]), d)
            for meta, d in read_experiments(args.experiments, "battery")]
    metrics, curves, refs = collect(jobs, s.recovery_fraction, s.reference_window, s.baseline_window, s.plot_before)
    order = s.given.get("changes") or None
    treatments = list(s.treatments)
    stats = battery_stats(metrics, treatments, s.alpha, order)
    deploy = deploy_tests(metrics, treatments, s.alpha, order)
    forms = sorted({m.get("deploy_maps", "keep") for _, _, m, *_ in jobs if m.get("deployed")})  # older: keep
    settings = {**s.as_dict(), "battery_generations": int(metrics["horizon"].max()) if len(metrics) else 0,
                "deploy_maps": forms}
    tables = {"metrics": metrics, "curves": curves, "references": refs, "stats": stats, "deploy": deploy,
              "cells": cell_table(metrics, order)}
    for name, path in out.items():
        if name in tables:
            data = tables[name].to_csv(index=False, float_format="%.6g").encode()
        elif name == "summary":
            data = summary_html(metrics, stats, deploy, settings, order).encode()
        else:
            data = stats_html(stats, s.alpha, order).encode()
        atomic_write_bytes(path, data)
    return 0
