"""The ``edqd`` command: one run, pictures of the arena, and the analysis steps the workflow calls.

Pictures: ``edqd snapshot`` (PNG of the arena) and ``edqd animate`` (GIF of one lifetime of a run).
Progress of a workflow run (in a second terminal): ``edqd progress`` (``--watch 30`` to follow it).

Every subcommand checks its input before any simulation and exits with status 2 and a one-line
message naming the bad field (or, for a damaged run file, the file).

Analysis steps (the workflow's rules, in order; each writes exactly the files named by ``--out``, whose
names say what they hold):
    edqd optimum     run.npz of every run -> optimum.npz (best fitness per cell, docs/metrics.md)
    edqd metrics     runs + histories + optimum -> runs.csv, n_occ_history.csv, maps.npz, localmaps.csv
    edqd stats       runs.csv -> n_occ.csv, localmap_precision.csv, swarm_map_precision.csv, omnibus.csv
    edqd tables      runs.csv + stats -> uniqB, numBehaviours, precisionLM, swarmP, paper_comparison
                     (.csv, .tex, .html) and pairwise_tests.html
    edqd figures     runs.csv + n_occ_history.csv + maps.npz -> the paper's figures (.png, .pdf)
    edqd config-report   the resolved config -> config.yaml and config.html for the report
    edqd ablation-compare   runs.csv + stats of both readings of the fidelity ablation -> comparison
                     (.csv, .html, .tex): the paper's conclusions under the authors' code and the paper's text

The robustness experiment (a token colour vanishes after the run; docs/metrics.md, "Robustness"):
    edqd robustness          a run's final state -> adaptation.csv, library.csv, experiment.json
    edqd robustness-analyse  every experiment -> metrics.csv, curves.csv, stats.csv, a table per metric
                             (.html) and summary.html (hypothesis, design and the result, from the data)
    edqd robustness-figures  metrics.csv + curves.csv -> fitness_around_change, recovery_survival,
                             library_best_violin (.png, .pdf)

The battery of changed worlds (beyond the paper, issue 12; docs/metrics.md, "The battery"):
    edqd battery             a run's final state and one named change -> library.csv, adaptation.csv,
                             deployed.csv, experiment.json
    edqd battery-analyse     every experiment -> metrics.csv, curves.csv, references.csv, stats.csv,
                             deploy.csv, cells.csv, tests.html and summary.html (with the verdict per change)
    edqd battery-figures     curves.csv + references.csv -> one figure per change (.png, .pdf)
"""

from __future__ import annotations

import argparse
import functools
import json
import logging
import math
import sys
import traceback
from collections.abc import Callable
from pathlib import Path

from edqd._io import RunFileError, check_out_dir, check_out_file
from edqd._rng import check_seed
from edqd._validate import ConfigFileError

# Each subcommand imports what it needs inside its function (cmd_<name>): the workflow reruns a step when a
# source file it can import changes, found from these imports (edqd.stages), so a module imported here, at the
# top, would belong to every step.


def _config_json(args: argparse.Namespace) -> object:
    """``--config-json``, parsed: inline JSON, or ``@FILE`` for JSON in a file (the workflow writes one per step)."""
    text = args.config_json
    if text.startswith("@"):
        try:
            text = Path(text[1:]).read_text()
        except OSError as e:
            raise ConfigFileError(f"--config-json: cannot read {text[1:]} ({e.strerror or e})") from e
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigFileError(f"--config-json: not valid JSON ({e})") from e


def _read_config(args: argparse.Namespace) -> dict:
    if getattr(args, "config_json", None):
        return _config_json(args)
    from edqd.config import load_config

    return load_config(args.config, args.preset)


def _add_config_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", default="config.yaml", help="YAML config (default: config.yaml)")
    p.add_argument("--preset", default=None, help="preset of the config to apply: smoke, quick, ... (default: paper)")
    p.add_argument("--config-json", default=None,
                   help="the resolved config as JSON, or @FILE for JSON in a file (used by the workflow)")


def cmd_run(args: argparse.Namespace) -> int:
    """`edqd run`: one run of one treatment and seed to run.npz and history.csv, resuming its checkpoint."""
    from edqd.config import RunConfig
    from edqd.run import run

    cfg = RunConfig.from_dict(_read_config(args))
    if args.generations is not None:
        cfg = RunConfig(cfg.sim, cfg.evo, cfg.lifetime, args.generations, cfg.checkpoint_every, cfg.log_every)
    run(cfg, args.treatment, args.seed, args.out)
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    """`edqd snapshot`: a PNG of the arena after some iterations with random controllers."""
    from edqd.config import RunConfig
    from edqd.evo import random_genomes
    from edqd.sim import Swarm
    from edqd.viz.arena import snapshot

    cfg = RunConfig.from_dict(_read_config(args))
    genomes = random_genomes(cfg.sim.n_robots, cfg.sim.n_weights, args.seed, cfg.evo.init_weights)
    sw = Swarm(cfg.sim, args.seed, genomes)  # the controllers a run of this seed starts with
    sw.step(args.iterations)
    zoom = tuple(args.zoom) if args.zoom else None
    path = snapshot(sw, args.out, rays=args.rays, zoom=zoom)
    print(path)
    return 0


def cmd_animate(args: argparse.Namespace) -> int:
    """`edqd animate`: a GIF (or MP4) of one lifetime of a run, robots coloured by behaviour cell."""
    from edqd.config import RunConfig
    from edqd.viz.animation import animate_run

    if args.svg is not None and args.out.suffix.lower() != ".gif":
        raise ConfigFileError(f"--svg: needs --out to be a .gif, got {args.out.name}")
    cfg = RunConfig.from_dict(_read_config(args))
    path = animate_run(cfg, args.treatment, args.seed, args.out, generations=args.generations, state=args.state,
                       every=args.every, fps=args.fps, dpi=args.dpi)
    if args.svg is not None:
        from edqd._io import atomic_write_bytes
        from edqd.viz.pages import gif_svg

        atomic_write_bytes(args.svg, gif_svg(path).encode())
    print(path)
    return 0


# ------------------------------------------------------------------------------------------------------
# analysis steps (called by the workflow's rules)
# ------------------------------------------------------------------------------------------------------


def _analysis_settings(args: argparse.Namespace) -> dict:
    """The analysis settings of ``--config-json`` (a flat mapping), checked; errors name the key."""
    s = _config_json(args) if args.config_json else {}
    if not isinstance(s, dict):
        raise ConfigFileError(f"--config-json: must be a JSON object, got {type(s).__name__}")
    from edqd.analysis import TREATMENTS

    t = s.get("treatments", list(TREATMENTS))
    if not isinstance(t, list) or not t or not all(isinstance(x, str) for x in t) or len(set(t)) != len(t):
        raise ConfigFileError(f"treatments: got {t!r}, allowed: a list of distinct treatment names")
    alpha = s.get("alpha", 0.05)
    if isinstance(alpha, bool) or not isinstance(alpha, int | float) or not 0 < alpha < 1:
        raise ConfigFileError(f"alpha: got {alpha!r}, allowed: a number in (0, 1)")
    seed = check_seed(s.get("drawn_seed", 0), "drawn_seed")
    return {**s, "treatments": t, "alpha": float(alpha), "drawn_seed": seed}


DPI = (50, 1200)
"""The resolutions (analysis.dpi) of the figures' PNGs, as the workflow's schema allows them."""


def _dpi(s: dict) -> int:
    dpi = s.get("dpi", 200)
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not DPI[0] <= dpi <= DPI[1]:
        raise ConfigFileError(f"dpi: got {dpi!r}, allowed: an integer in [{DPI[0]}, {DPI[1]}]")
    return dpi


def _out_names(paths: list[Path], allowed: dict[str, tuple[str, ...]]) -> dict[str, Path]:
    """``--out`` files by stem; each stem must be one of ``allowed`` with one of its suffixes."""
    out: dict[str, Path] = {}
    for p in paths:
        if p.stem not in allowed or p.suffix not in allowed[p.stem]:
            names = sorted(f"{k}{x}" for k, v in allowed.items() for x in v)
            raise ValueError(f"--out: {p.name}: not a file this step writes; allowed names: {names}")
        out[p.stem] = p
    return out


def _read_csv(path: Path, what: str):
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing ({what})") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise RunFileError(f"{path}: unreadable {what} ({e})") from e
    if what == "metrics" and df.empty:  # `edqd metrics` writes a row per run and refuses no runs
        raise RunFileError(f"{path}: no runs in the metrics table; rerun `edqd metrics`")
    return df


def _read_stats(path: Path):
    df = _read_csv(path, "pairwise statistics")
    if "note" in df.columns:
        df["note"] = df["note"].fillna("")
    return df


def cmd_optimum(args: argparse.Namespace) -> int:
    """`edqd optimum`: the best fitness per cell over every run of every treatment (precision's reference)."""
    import numpy as np

    from edqd._io import save_npz
    from edqd.analysis._aggregate import optimum_of_runs
    from edqd.record import read_run

    runs = [read_run(p) for p in args.runs]
    sizes = {d.localmap_fitness.shape[1:] for d in runs}
    if len(sizes) != 1:
        raise ValueError(f"runs: maps of different sizes {sorted(sizes)}; all runs must share evo.n_bins")
    opt = optimum_of_runs(runs)
    save_npz(args.out, {"fitness": opt, "n_runs": np.array(len(runs)),
                        "treatments": np.array(sorted({d.treatment for d in runs}))})
    logging.getLogger("edqd.analysis").info("optimum over %d runs: %d of %d cells filled -> %s", len(runs),
                                            int((opt != -1).sum()), opt.size, args.out)
    return 0


def cmd_metrics(args: argparse.Namespace) -> int:
    """`edqd metrics`: per-run metrics, the n_occ history and the maps of every run."""
    from edqd._io import atomic_write_bytes, load_npz, save_npz
    from edqd.analysis._aggregate import metrics_tables

    out = _out_names(args.out, {"runs": (".csv",), "n_occ_history": (".csv",), "maps": (".npz",),
                                "localmaps": (".csv",)})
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


def cmd_stats(args: argparse.Namespace) -> int:
    """`edqd stats`: the paper's test chain for every pair of treatments, per metric."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._aggregate import PAIRWISE, omnibus_stats, pairwise_stats

    s = _analysis_settings(args)
    out = _out_names(args.out, {**{k: (".csv",) for k in PAIRWISE}, "omnibus": (".csv",)})
    metrics = _read_csv(args.metrics, "metrics")
    for name, path in out.items():
        if name == "omnibus":
            table = omnibus_stats(metrics, s["treatments"], s["alpha"])
        else:
            table = pairwise_stats(metrics, name, s["treatments"], s["alpha"])
        atomic_write_bytes(path, table.to_csv(index=False, float_format="%.6g").encode())
    return 0


def cmd_tables(args: argparse.Namespace) -> int:
    """`edqd tables`: the paper's tables (CSV, LaTeX, HTML) and the comparison with the paper's numbers."""
    from edqd.analysis._aggregate import PAIRWISE
    from edqd.analysis._tables import table_name, write_table

    s = _analysis_settings(args)
    for p in args.out:
        table_name(p)  # check every name before writing anything
    metrics = _read_csv(args.metrics, "metrics")
    stats, omnibus = {}, None
    for p in args.stats:
        if p.stem in PAIRWISE:
            stats[p.stem] = _read_stats(p)
        elif p.stem == "omnibus":
            omnibus = _read_csv(p, "omnibus statistics")
        else:
            raise ValueError(f"--stats: {p.name}: not a statistics file; allowed: "
                             f"{sorted(f'{k}.csv' for k in [*PAIRWISE, 'omnibus'])}")
    missing = sorted(set(PAIRWISE) - set(stats)) + ([] if omnibus is not None else ["omnibus"])
    if missing:
        raise ValueError(f"--stats: missing {[f'{m}.csv' for m in missing]}")
    for p in args.out:
        write_table(p, metrics, stats, omnibus, s["treatments"], s["drawn_seed"], s["alpha"])
    return 0


def cmd_figures(args: argparse.Namespace) -> int:
    """`edqd figures`: the paper's figures (PNG, PDF), the map geometry read from the runs."""
    from edqd._io import load_npz
    from edqd.analysis._figures import FigureData, figure_name, write_figures
    from edqd.record import map_geometry, read_run

    s = _analysis_settings(args)
    for p in args.out:
        figure_name(p)  # check every name before drawing anything
    span = s.get("smoothing_span", 0.05)
    if isinstance(span, bool) or not isinstance(span, int | float) or not 0 <= span <= 1:
        raise ConfigFileError(f"smoothing_span: got {span!r}, allowed: a number in [0, 1]")
    dpi = _dpi(s)
    maps = load_npz(args.maps, ("treatment", "seed", "expressed", "swarm_map"))
    n_bins, bin_scale = map_geometry([read_run(p) for p in args.runs])  # the runs' bins, not the config's
    data = FigureData(metrics=_read_csv(args.metrics, "metrics"), history=_read_csv(args.history, "history"),
                      maps=maps, treatments=tuple(s["treatments"]), drawn_seed=s["drawn_seed"],
                      smoothing_span=float(span), n_bins=n_bins, bin_scale=bin_scale)
    write_figures(data, args.out, dpi=dpi)
    return 0


def cmd_config_report(args: argparse.Namespace) -> int:
    """`edqd config-report`: the resolved config as YAML and HTML, for the report."""
    import yaml

    from edqd._io import atomic_write_bytes
    from edqd.viz.pages import config_page

    cfg = _read_config(args)
    for p in args.out:
        _out_names([p], {"config": (".yaml", ".html")})
    class _Dumper(yaml.SafeDumper):  # lists of numbers or strings on one line, mappings as blocks
        pass

    def _list(dumper, data):
        flow = all(not isinstance(x, dict | list) for x in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    _Dumper.add_representer(list, _list)
    text = yaml.dump(cfg, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=100)
    for p in args.out:
        if p.suffix == ".yaml":
            atomic_write_bytes(p, text.encode())
        else:
            atomic_write_bytes(p, config_page(text, str(cfg.get("preset", "paper"))).encode())
    return 0


def cmd_ablation_compare(args: argparse.Namespace) -> int:
    """`edqd ablation-compare`: the paper's conclusions under the authors' code and under its text."""
    from edqd.analysis._ablation import READINGS, ablation_comparison, write_comparison
    from edqd.analysis._aggregate import PAIRWISE

    s = _analysis_settings(args)
    for p in args.out:  # check every name before reading anything
        _out_names([p], {"comparison": (".csv", ".html", ".tex")})
    metrics, stats = {}, {}
    for reading, paths in zip(READINGS, (args.authors, args.paper), strict=True):
        stats[reading] = {}
        for p in paths:
            if p.name == "runs.csv":
                metrics[reading] = _read_csv(p, "metrics")
            elif p.stem in PAIRWISE and p.suffix == ".csv":
                stats[reading][p.stem] = _read_stats(p)
            else:
                raise ValueError(f"--{reading}: {p.name}: not an input of the comparison; allowed: runs.csv, "
                                 f"{', '.join(f'{k}.csv' for k in PAIRWISE)}")
        missing = ([] if reading in metrics else ["runs.csv"]) + [f"{k}.csv" for k in PAIRWISE
                                                                 if k not in stats[reading]]
        if missing:
            raise ValueError(f"--{reading}: missing {missing}")
    table = ablation_comparison(metrics, stats, s["treatments"])
    for p in args.out:
        write_comparison(p, table, s)
    return 0


def cmd_progress(args: argparse.Namespace) -> int:
    """`edqd progress`: where the latest workflow run stands (jobs done, runs going, time left)."""
    import time

    from edqd.progress import latest_log, parse_log, report

    log = latest_log(args.dir)
    if log is None:
        raise ConfigFileError(f"--dir: {args.dir} has no Snakemake log (.snakemake/log/): the workflow has not run "
                              "there")
    while True:
        p = parse_log(log.read_text(errors="replace"))
        p.log = log
        print(report(p, args.dir), flush=True)
        if args.watch is None or sum(p.done(r) for r in p.planned) == sum(p.planned.values()):
            return 0
        time.sleep(args.watch)
        print()


def cmd_robustness(args: argparse.Namespace) -> int:
    """`edqd robustness`: a run's final swarm in a world where one token colour vanished."""
    from edqd.config import RunConfig
    from edqd.robustness import check_group, robustness_run

    cfg = RunConfig.from_dict(_read_config(args))
    robustness_run(cfg, args.treatment, args.seed, args.run_dir, args.out, check_group(args.vanish),
                   args.generations, args.move_to_other)
    return 0


def _robustness_settings(args: argparse.Namespace) -> dict:
    """The analysis settings plus the robustness ones (recovery_fraction, baseline_window, ...), checked."""
    s = _analysis_settings(args)  # keeps every other key of --config-json as given
    s["dpi"] = _dpi(s)
    for key, lo, default in (("baseline_window", 1, 10), ("plot_before", 0, 50)):
        v = s.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ConfigFileError(f"{key}: got {v!r}, allowed: an integer >= {lo}")
        s[key] = v
    f = s.get("recovery_fraction", 0.9)
    if isinstance(f, bool) or not isinstance(f, int | float) or not 0 < f <= 1:
        raise ConfigFileError(f"recovery_fraction: got {f!r}, allowed: a number in (0, 1]")
    s["recovery_fraction"] = float(f)
    return s


def _read_experiments(dirs: list[Path], command: str) -> list[tuple[dict, Path]]:
    """(experiment.json's content, its directory) of each directory that `edqd {command}` wrote.

    One reading for both analyses (robustness, battery), so that a missing or broken file is refused alike.
    """
    out = []
    for d in dirs:
        try:
            meta = json.loads((d / "experiment.json").read_text())
        except FileNotFoundError:
            raise RunFileError(f"{d / 'experiment.json'}: missing (run `edqd {command}` first)") from None
        except json.JSONDecodeError as e:
            raise RunFileError(f"{d / 'experiment.json'}: unreadable ({e})") from e
        out.append((meta, d))
    return out


def cmd_robustness_analyse(args: argparse.Namespace) -> int:
    """`edqd robustness-analyse`: metrics, statistics and summary of the robustness experiment."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._robustness_results import METRICS, collect, metric_html, robustness_stats, summary_html

    s = _robustness_settings(args)
    out = _out_names(args.out, {"metrics": (".csv",), "curves": (".csv",), "stats": (".csv",),
                                "summary": (".html",), **{m: (".html",) for m in METRICS}})
    jobs = [(meta["treatment"], meta["seed"], meta["change"], Path(meta["run_dir"]), d)
            for meta, d in _read_experiments(args.experiments, "robustness")]
    metrics, curves = collect(jobs, s["recovery_fraction"], s["baseline_window"], s["plot_before"])
    stats = robustness_stats(metrics, s["treatments"], s["alpha"])
    settings = {**s, "robustness_generations": int(metrics["horizon"].max()) if len(metrics) else 0,
                "move_to_other": bool(s.get("move_to_other", False))}
    for name, path in out.items():
        if name in ("metrics", "curves", "stats"):
            table = {"metrics": metrics, "curves": curves, "stats": stats}[name]
            data = table.to_csv(index=False, float_format="%.6g").encode()
        elif name == "summary":
            data = summary_html(metrics, stats, settings).encode()
        else:
            data = metric_html(stats, name, s["alpha"]).encode()
        atomic_write_bytes(path, data)
    return 0


def _experiment_figures(args: argparse.Namespace, settings: dict, tables: dict[str, str],
                        write: Callable[..., None]) -> int:
    """``write`` on the tables ``tables`` names (flag -> what it is, in ``write``'s order), the figures' settings.

    The caller imports ``write``: each step then reaches only its own module (edqd.stages).
    """
    frames = [_read_csv(getattr(args, flag), label) for flag, label in tables.items()]
    write(*frames, settings["treatments"], args.out, dpi=settings["dpi"])
    return 0


def cmd_robustness_figures(args: argparse.Namespace) -> int:
    """`edqd robustness-figures`: the robustness experiment's figures (PNG, PDF)."""
    from edqd.analysis._robustness_results import write_figures

    return _experiment_figures(args, _robustness_settings(args),
                               {"metrics": "robustness metrics", "curves": "robustness curves"}, write_figures)


def _battery_json(args: argparse.Namespace) -> dict:
    """``--battery-json``: the changes' parameters and what the maps hold when the library is deployed.

    The keys: poison_value, relocate_min_radius, scarcity_counts, deploy_maps.
    """
    if not args.battery_json:
        return {}
    s = _config_json(argparse.Namespace(config_json=args.battery_json))
    if not isinstance(s, dict):
        raise ConfigFileError(f"--battery-json: got {type(s).__name__}, allowed: a JSON object")
    return s


def cmd_battery(args: argparse.Namespace) -> int:
    """`edqd battery`: a run's final swarm after one named change of the battery."""
    from edqd.battery import DEPLOY_MAPS, battery_run, check_deploy_maps
    from edqd.changes import change_named
    from edqd.config import RunConfig

    params = _battery_json(args)
    deploy_maps = check_deploy_maps(params.get("deploy_maps", DEPLOY_MAPS[0]))
    changes = [change_named(name, params) for name in args.change]
    if len(args.out) != len(changes):
        raise ConfigFileError(f"--out: got {len(args.out)} directories, allowed: one per --change ({len(changes)})")
    cfg = RunConfig.from_dict(_read_config(args))
    for change in changes:  # every check before the first simulation
        change.check(cfg.sim.token_counts)
    for change, out in zip(changes, args.out, strict=True):
        battery_run(cfg, args.treatment, args.seed, args.run_dir, out, change, args.generations,
                    deploy=not args.no_deploy, deploy_maps=deploy_maps)
    return 0


def _battery_settings(args: argparse.Namespace) -> dict:
    """The robustness settings plus the battery's: reference_window and the order of the changes."""
    s = _robustness_settings(args)
    v = s.get("reference_window", 10)
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise ConfigFileError(f"reference_window: got {v!r}, allowed: an integer >= 1")
    s["reference_window"] = v
    return s


def cmd_battery_analyse(args: argparse.Namespace) -> int:
    """`edqd battery-analyse`: metrics, statistics, verdicts and summary of the battery."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._battery import (
        battery_stats,
        cell_table,
        collect,
        deploy_tests,
        stats_html,
        summary_html,
    )

    s = _battery_settings(args)
    out = _out_names(args.out, {k: (".csv",) for k in ("metrics", "curves", "references", "stats", "deploy",
                                                        "cells")} | {"summary": (".html",), "tests": (".html",)})
    jobs = [(meta["treatment"], meta["seed"], meta, Path(meta["run_dir"]), d)
            for meta, d in _read_experiments(args.experiments, "battery")]
    metrics, curves, refs = collect(jobs, s["recovery_fraction"], s["reference_window"], s["baseline_window"],
                                    s["plot_before"])
    order = s.get("changes") or None
    stats = battery_stats(metrics, s["treatments"], s["alpha"], order)
    deploy = deploy_tests(metrics, s["treatments"], s["alpha"], order)
    forms = sorted({m.get("deploy_maps", "keep") for _, _, m, *_ in jobs if m.get("deployed")})  # older: keep
    settings = {**s, "battery_generations": int(metrics["horizon"].max()) if len(metrics) else 0,
                "deploy_maps": forms}
    tables = {"metrics": metrics, "curves": curves, "references": refs, "stats": stats, "deploy": deploy,
              "cells": cell_table(metrics, order)}
    for name, path in out.items():
        if name in tables:
            data = tables[name].to_csv(index=False, float_format="%.6g").encode()
        elif name == "summary":
            data = summary_html(metrics, stats, deploy, settings, order).encode()
        else:
            data = stats_html(stats, s["alpha"], order).encode()
        atomic_write_bytes(path, data)
    return 0


def cmd_battery_figures(args: argparse.Namespace) -> int:
    """`edqd battery-figures`: one figure per change of the battery (PNG, PDF)."""
    from edqd.analysis._battery import write_figures

    return _experiment_figures(args, _battery_settings(args),
                               {"curves": "battery curves", "references": "battery references"}, write_figures)


def _analysis_step(fn):
    """Run an analysis step, reporting a damaged or missing input file in one line (exit status 2)."""

    @functools.wraps(fn)  # keeps the name cmd_<subcommand> (edqd.stages finds a step's code by it)
    def wrapper(args: argparse.Namespace) -> int:
        try:
            return fn(args)
        except RunFileError as e:
            print(f"edqd {args.command}: error: {e}", file=sys.stderr)
            return 2

    return wrapper


# ------------------------------------------------------------------------------------------------------
# arguments: each flag's value is checked as it is parsed; an error is one line naming the flag
# ------------------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (``edqd run: error: argument --seed: ...``), status 2, no usage."""

    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _arg(check, allowed: str):
    """An argparse type: ``check(text)`` gives the value or raises ValueError; the message says what is allowed."""

    def parse(text: str):
        try:
            return check(text)
        except (ValueError, OverflowError):
            shown = text if _is_number(text) else repr(text)  # -1 as in the config's messages, 'x' quoted
            raise argparse.ArgumentTypeError(f"got {shown}, allowed: {allowed}") from None

    parse.__name__ = allowed  # argparse names the type in some messages
    return parse


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return text.strip() == text


def _int_at_least(lo: int):
    def check(text: str) -> int:
        v = int(text)
        if v < lo:
            raise ValueError(text)
        return v

    return _arg(check, f"an integer >= {lo}")


def _finite(lo_exclusive: float | None = None):
    def check(text: str) -> float:
        v = float(text)
        if not math.isfinite(v) or (lo_exclusive is not None and not v > lo_exclusive):
            raise ValueError(text)
        return v

    return _arg(check, "a finite number" + ("" if lo_exclusive is None else f" > {lo_exclusive:g}"))


def _seed_text(text: str) -> int:
    return check_seed(int(text))


def _out(check, allowed: str):
    """An argparse type for an output path: ``check`` (edqd._io) refuses a path that cannot be written."""

    def parse(text: str) -> Path:
        try:
            return check(text, "")
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e).removeprefix(": ")) from None

    parse.__name__ = allowed
    return parse


_SEED = _arg(_seed_text, "an integer >= 0 and < 2**63")
_OUT_DIR = _out(check_out_dir, "a writable directory")
_OUT_FILE = _out(check_out_file, "a writable file")


def _add_final_state_args(p: argparse.ArgumentParser) -> None:
    """The arguments of a job that goes on from a finished run's final state in a changed world.

    For `edqd robustness` and `edqd battery`: the run's config, which run, where it is, and K.
    """
    _add_config_args(p)
    p.add_argument("--treatment", required=True, help="EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps")
    p.add_argument("--seed", required=True, type=_SEED, help="integer >= 0")
    p.add_argument("--run-dir", required=True, type=Path, help="the run's directory (final_state.pkl, run.npz, ...)")
    p.add_argument("--generations", required=True, type=_int_at_least(1),
                   help="K: generations of evolution after the change")


def _add_experiment_figures_args(p: argparse.ArgumentParser, analyse: str, tables: tuple[str, ...],
                                 out_help: str) -> None:
    """The flags of `edqd robustness-figures` and `edqd battery-figures`: each table of `edqd {analyse}`, the rest."""
    for table in tables:
        p.add_argument(f"--{table}", required=True, type=Path, help=f"{table}.csv of `edqd {analyse}`")
    p.add_argument("--config-json", default=None, help='{"treatments": [...], "dpi": 200}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE, help=out_help)


def build_parser() -> argparse.ArgumentParser:
    """The `edqd` command line: every subcommand with its arguments (the workflow's rules call them)."""
    ap = _Parser(prog="edqd", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("run", help="one run of one treatment and seed: run.npz and history.csv")
    _add_config_args(p)
    p.add_argument("--treatment", required=True, help="EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps")
    p.add_argument("--seed", required=True, type=_SEED, help="integer >= 0")
    p.add_argument("--out", required=True, type=_OUT_DIR, help="output directory of the run")
    p.add_argument("--generations", type=_int_at_least(1), default=None, help="override run.generations")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("snapshot", help="PNG of the arena after some iterations with random controllers")
    _add_config_args(p)
    p.add_argument("--seed", type=_SEED, default=1)
    p.add_argument("--iterations", type=_int_at_least(0), default=300)
    p.add_argument("--rays", action="store_true", help="draw the 12 sensor rays of every robot")
    p.add_argument("--zoom", type=_finite(), nargs=3, metavar=("X", "Y", "HALF_WIDTH"), help="zoom on a square")
    p.add_argument("--out", type=_OUT_FILE, default="arena.png")
    p.set_defaults(func=cmd_snapshot)

    p = sub.add_parser("animate", help="GIF (or MP4) of one lifetime of a run, robots coloured by behaviour cell")
    _add_config_args(p)
    p.add_argument("--treatment", required=True, help="EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps")
    p.add_argument("--seed", type=_SEED, default=0, help="integer >= 0 (default: 0)")
    p.add_argument("--out", type=_OUT_FILE, default="anim.gif", help=".gif, or .mp4 if ffmpeg is installed")
    p.add_argument("--generations", type=_int_at_least(0), default=None,
                   help="generations to run before the animated lifetime (default: run.generations, or the "
                        "checkpoint's with --state; 0: the first lifetime)")
    p.add_argument("--state", type=Path, default=None,
                   help="start from this checkpoint.pkl of `edqd run` (same config, treatment and seed)")
    p.add_argument("--every", type=_int_at_least(1), default=4, help="iterations between frames (default: 4)")
    p.add_argument("--fps", type=_finite(0), default=20.0, help="frames per second (default: 20)")
    p.add_argument("--dpi", type=_int_at_least(10), default=100,
                   help="resolution: 100 gives 880 x 700 px (default: 100)")
    p.add_argument("--svg", type=_OUT_FILE, default=None,
                   help="also write an SVG with the GIF inside (it plays in Snakemake's report and any browser)")
    p.set_defaults(func=cmd_animate)

    p = sub.add_parser("optimum", help="best fitness per cell over every run of every treatment -> optimum.npz")
    p.add_argument("--runs", required=True, nargs="+", type=Path, help="run.npz of every run")
    p.add_argument("--out", required=True, type=_OUT_FILE, help="optimum.npz to write")
    p.set_defaults(func=_analysis_step(cmd_optimum))

    p = sub.add_parser("metrics", help="per-run metrics, the n_occ history and the maps of every run")
    p.add_argument("--runs", required=True, nargs="+", type=Path, help="run.npz of every run")
    p.add_argument("--histories", required=True, nargs="+", type=Path, help="history.csv of each run, same order")
    p.add_argument("--optimum", required=True, type=Path, help="optimum.npz from `edqd optimum`")
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE,
                   help="runs.csv, n_occ_history.csv, maps.npz, localmaps.csv")
    p.set_defaults(func=_analysis_step(cmd_metrics))

    p = sub.add_parser("stats", help="the paper's test chain for every pair of treatments, per metric")
    p.add_argument("--metrics", required=True, type=Path, help="runs.csv from `edqd metrics`")
    p.add_argument("--config-json", default=None, help='{"treatments": [...], "alpha": 0.05}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE,
                   help="n_occ.csv, localmap_precision.csv, swarm_map_precision.csv, omnibus.csv")
    p.set_defaults(func=_analysis_step(cmd_stats))

    p = sub.add_parser("tables", help="the paper's tables (CSV, LaTeX, HTML) and the comparison with the paper")
    p.add_argument("--metrics", required=True, type=Path, help="runs.csv from `edqd metrics`")
    p.add_argument("--stats", required=True, nargs="+", type=Path, help="the CSV files of `edqd stats`")
    p.add_argument("--config-json", default=None, help='{"treatments": [...], "alpha": 0.05, "drawn_seed": 0}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE,
                   help="{uniqB,numBehaviours,precisionLM,swarmP,paper_comparison}.{csv,tex,html}, pairwise_tests.html")
    p.set_defaults(func=_analysis_step(cmd_tables))

    p = sub.add_parser("figures", help="the paper's figures (PNG, PDF)")
    p.add_argument("--metrics", required=True, type=Path, help="runs.csv from `edqd metrics`")
    p.add_argument("--history", required=True, type=Path, help="n_occ_history.csv from `edqd metrics`")
    p.add_argument("--maps", required=True, type=Path, help="maps.npz from `edqd metrics`")
    p.add_argument("--runs", required=True, nargs="+", type=Path,
                   help="run.npz of every run: the maps' geometry (n_bins, evo.bin_scale) is theirs")
    p.add_argument("--config-json", default=None,
                   help='{"treatments": [...], "drawn_seed": 0, "smoothing_span": 0.05, "dpi": 200}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE, help="figure files, e.g. n_occ_violin.png")
    p.set_defaults(func=_analysis_step(cmd_figures))

    p = sub.add_parser("config-report", help="the resolved config as YAML and HTML, for the report")
    _add_config_args(p)
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE, help="config.yaml and/or config.html")
    p.set_defaults(func=cmd_config_report)

    p = sub.add_parser("ablation-compare",
                       help="the fidelity ablation: the paper's conclusions under the authors' code and its text")
    p.add_argument("--authors", required=True, nargs="+", type=Path,
                   help="runs.csv and the pairwise stats CSVs of the authors' reading")
    p.add_argument("--paper", required=True, nargs="+", type=Path,
                   help="runs.csv and the pairwise stats CSVs of the paper's reading")
    p.add_argument("--config-json", default=None,
                   help='{"treatments": [...], "alpha": 0.05}, and for the captions "preset", "seeds", '
                        '"generations", "paper_reading", "authors_reading"')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE, help="comparison.csv, .html and/or .tex")
    p.set_defaults(func=_analysis_step(cmd_ablation_compare))

    p = sub.add_parser("progress", help="where the latest workflow run stands: jobs done, runs going, time left")
    p.add_argument("--dir", type=Path, default=Path("."), help="the workflow's directory (default: .)")
    p.add_argument("--watch", type=float, default=None, metavar="SECONDS",
                   help="print again every SECONDS until the run is done")
    p.set_defaults(func=cmd_progress)

    p = sub.add_parser("robustness", help="a run's final swarm in a world where one token colour vanished")
    _add_final_state_args(p)
    p.add_argument("--vanish", required=True, help="the colour that vanishes: green (group 0) or red (group 1)")
    p.add_argument("--move-to-other", action="store_true", help="the vanished count moves to the other colour")
    p.add_argument("--out", required=True, type=_OUT_DIR, help="output directory of the experiment")
    p.set_defaults(func=_analysis_step(cmd_robustness))

    p = sub.add_parser("robustness-analyse", help="metrics, statistics and summary of the robustness experiment")
    p.add_argument("--experiments", required=True, nargs="+", type=Path, help="directories of `edqd robustness`")
    p.add_argument("--config-json", default=None,
                   help='{"treatments": [...], "alpha": 0.05, "recovery_fraction": 0.9, "baseline_window": 10, '
                        '"plot_before": 50, "generations": G, "seeds": n, "move_to_other": false}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE,
                   help="metrics.csv, curves.csv, stats.csv, summary.html, {metric}.html")
    p.set_defaults(func=_analysis_step(cmd_robustness_analyse))

    p = sub.add_parser("robustness-figures", help="figures of the robustness experiment (PNG, PDF)")
    _add_experiment_figures_args(p, "robustness-analyse", ("metrics", "curves"), "e.g. fitness_around_change.png")
    p.set_defaults(func=_analysis_step(cmd_robustness_figures))

    p = sub.add_parser("battery", help="a run's final swarm after one named change of the battery (issue 12)")
    _add_final_state_args(p)
    p.add_argument("--change", required=True, nargs="+",
                   help="one or more of vanish-{green,red}, vanish_replace-{green,red}, poison-{green,red}, "
                        "relocate, scarcity (one after the other, each from the run's final state)")
    p.add_argument("--no-deploy", action="store_true", help="skip the library deployed (no deployed.csv)")
    p.add_argument("--battery-json", default=None,
                   help='the changes\' parameters and the maps at deployment, or @FILE: {"poison_value": -1, '
                        '"relocate_min_radius": 0.7, "scarcity_counts": [30, 30], "deploy_maps": "library"}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_DIR,
                   help="output directory of each change's experiment, in the order of --change")
    p.set_defaults(func=_analysis_step(cmd_battery))

    p = sub.add_parser("battery-analyse", help="metrics, statistics, verdicts and summary of the battery")
    p.add_argument("--experiments", required=True, nargs="+", type=Path, help="directories of `edqd battery`")
    p.add_argument("--config-json", default=None,
                   help='{"treatments": [...], "alpha": 0.05, "recovery_fraction": 0.9, "reference_window": 10, '
                        '"baseline_window": 10, "plot_before": 50, "changes": [...], "generations": G, "seeds": n}')
    p.add_argument("--out", required=True, nargs="+", type=_OUT_FILE,
                   help="metrics.csv, curves.csv, references.csv, stats.csv, deploy.csv, cells.csv, summary.html, "
                        "tests.html")
    p.set_defaults(func=_analysis_step(cmd_battery_analyse))

    p = sub.add_parser("battery-figures", help="one figure per change of the battery (PNG, PDF)")
    _add_experiment_figures_args(p, "battery-analyse", ("curves", "references"), "{change}.png and/or .pdf")
    p.set_defaults(func=_analysis_step(cmd_battery_figures))
    return ap


def main(argv: list[str] | None = None) -> int:
    """The ``edqd`` command. Every error is one line on stderr (the traceback too with ``-v``).

    Status 2: a bad input (a config value, a flag, an input or output file; the message names it), also
    when a system error (OSError) names the file. Status 1: an error the checks did not foresee, a bug to
    report with the output of ``-v``.
    """
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # a bad flag (one line on stderr, status 2) or --help (status 0)
        return e.code if isinstance(e.code, int) else 2
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"edqd {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, RunFileError) as e:  # config, treatment, seed, file errors name it
        if args.verbose:
            traceback.print_exc()
        print(f"edqd {args.command}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:  # unforeseen: still one line; -v shows where
        if args.verbose:
            traceback.print_exc()
        print(f"edqd {args.command}: error: unexpected {type(e).__name__}: {_one_line(e)} (edqd -v {args.command} "
              "... shows the traceback)", file=sys.stderr)
        return 1


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


if __name__ == "__main__":
    sys.exit(main())
