"""`edqd robustness-analyse`: metrics, statistics and summary of the robustness experiment."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from edqd.steps._analysis import ExperimentSettings, read_experiments
from edqd.steps._common import out_names


@dataclass(frozen=True)
class Settings(ExperimentSettings):
    """The treatments, alpha, and the recovery's measures; the summary reads generations and seeds as given."""


def main(args: argparse.Namespace) -> int:
    """Write each file of ``--out``: the tables (CSV), the summary and a page per metric (HTML)."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._robustness_results import METRICS, collect, metric_html, robustness_stats, summary_html

    s = Settings.from_json(args.config_json)
    out = out_names(args.out, {"metrics": (".csv",), "curves": (".csv",), "stats": (".csv",),
                               "summary": (".html",), **{m: (".html",) for m in METRICS}})
    jobs = [(meta["treatment"], meta["seed"], meta["change"], Path(meta["run_dir"]), d)
            for meta, d in read_experiments(args.experiments, "robustness")]
    metrics, curves = collect(jobs, s.recovery_fraction, s.baseline_window, s.plot_before)
    stats = robustness_stats(metrics, list(s.treatments), s.alpha)
    settings = {**s.as_dict(), "robustness_generations": int(metrics["horizon"].max()) if len(metrics) else 0}
    for name, path in out.items():
        if name in ("metrics", "curves", "stats"):
            table = {"metrics": metrics, "curves": curves, "stats": stats}[name]
            data = table.to_csv(index=False, float_format="%.6g").encode()
        elif name == "summary":
            data = summary_html(metrics, stats, settings).encode()
        else:
            data = metric_html(stats, name, s.alpha).encode()
        atomic_write_bytes(path, data)
    return 0
