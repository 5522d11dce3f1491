"""What the workflow's HTML report says of the results it reports, read from the results themselves.

``snakemake --report`` builds the report from the workflow's config, and Snakemake's config is the command
line's: a report made without the run's ``--config`` would label a smoke run's figures with the paper's 30
seeds and 1000 generations. So, when the command is a report (:func:`reporting`), the workflow follows the
results (:func:`follow_results`): the config they were made with is ``results/config.yaml`` (``edqd
config-report`` writes it with the tables and figures), and a ``--config`` that disagrees with it stops the
report with an error naming both. The report's home page (:func:`home_page`) is written from the results too:
the preset, the commit the analysis was made at (``results/provenance.json``, :func:`write_provenance`), the
paper's Table 3 beside ours and the count of the paper's conclusions that hold.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from edqd._validate import ConfigError

RESULTS_CONFIG = Path("results/config.yaml")
PROVENANCE = Path("results/provenance.json")
COMPARISON = Path("results/tables/paper_comparison.csv")


class ReportConfigError(ConfigError):
    """The command line's config disagrees with the config of the results the report would show.

    A ConfigError (the one class of every config check), so that the workflow catches one class.
    """


def reporting(argv: Sequence[str] | None = None) -> bool:
    """Whether this Snakemake process makes a report of existing results (``--report``, not ``--report-after-run``)."""
    argv = sys.argv if argv is None else argv
    if "--report-after-run" in argv:
        return False
    return any(a == "--report" or a.startswith("--report=") for a in argv)


def _plain(x: Any) -> Any:
    """``x`` as JSON holds it (tuples as lists), so that a config read back from YAML compares equal."""
    return json.loads(json.dumps(x))


def results_config(path: Path = RESULTS_CONFIG) -> dict[str, Any] | None:
    """The resolved config the results were made with, or None when there are no results yet."""
    import yaml

    if not path.exists():
        return None
    cfg = yaml.safe_load(path.read_text())
    return cfg if isinstance(cfg, dict) else None


def _differs(now: Any, ours: Any) -> bool:
    """Whether ``now`` differs from ``ours`` in what ``ours`` states.

    A key ``ours`` lacks (e.g. one added to the config since the results were made) does not count.
    """
    if isinstance(now, dict) and isinstance(ours, dict):
        return any(k not in now or _differs(now[k], v) for k, v in ours.items())
    return now != ours


def leaf_differences(now: Any, ours: Any, at: str = "") -> list[tuple[str, Any, Any]]:
    """(dotted key, value here, value in the results) of every value ``ours`` states that ``now`` does not have."""
    if isinstance(now, dict) and isinstance(ours, dict):
        return [d for k, v in ours.items()
                for d in leaf_differences(now.get(k), v, f"{at}.{k}" if at else str(k))]
    return [] if _plain(now) == _plain(ours) else [(at, now, ours)]


def differing(now: Mapping[str, Any], ours: Mapping[str, Any]) -> list[str]:
    """The top-level keys of the results' config ``ours`` whose values the resolved config ``now`` does not have."""
    now, ours = _plain(dict(now)), _plain(dict(ours))
    return sorted(k for k, v in ours.items() if k not in now or _differs(now[k], v))


def follow_results(config: dict[str, Any], overrides: Mapping[str, Any], given: bool,
                   resolve: Callable[[dict[str, Any], Mapping[str, Any]], dict[str, Any]],
                   path: Path = RESULTS_CONFIG) -> dict[str, Any]:
    """The ``--config`` values with which ``resolve`` gives the results' config: what a report must use.

    ``config`` is Snakemake's (config.yaml with the command line's values; its ``preset`` is set here to the
    results' when it follows them), ``overrides`` the command line's values, ``given`` whether the command named
    any config (``--config`` or ``--configfile``), ``resolve(config, overrides)`` the workflow's resolution. With
    no results, or results of the same config, ``overrides`` is returned as it is. Results of another config are
    followed when the command named none; when it named one, ReportConfigError names both.
    """
    ours = results_config(path)
    if ours is None:
        return dict(overrides)
    import copy

    now = resolve(copy.deepcopy(config), overrides)
    keys = differing(now, ours)
    if not keys:
        return dict(overrides)
    if given:
        leaves = sorted((d for d in leaf_differences(_plain(now), _plain(ours)) if d[0] != "preset"),
                        key=lambda d: d[0].count("."))  # top-level values (seeds, treatments) first
        both = "; ".join(f"{k}: {json.dumps(a)} here, {json.dumps(b)} there" for k, a, b in leaves[:6])
        both += f"; {len(leaves) - 6} more" if len(leaves) > 6 else ""
        raise ReportConfigError(
            f"snakemake --report: this command's config is not the one the results under {path.parent}/ were made "
            f"with (preset {now.get('preset')!r} here, {ours.get('preset')!r} in {path}; {both}). Leave out "
            "--config and --configfile to report the results as they are, or make them again with this config.")
    preset = ours.get("preset", "paper")
    followed = {"preset": preset}
    config["preset"] = preset
    trial = resolve(copy.deepcopy(config), followed)
    followed.update({k: ours[k] for k in differing(trial, ours) if k in ours})
    for k, v in followed.items():
        config[k] = copy.deepcopy(v)
    still = differing(resolve(copy.deepcopy(config), followed), ours)
    if still:
        raise ReportConfigError(f"snakemake --report: cannot follow the config of the results in {path}: "
                                f"{', '.join(still)} differ from what config.yaml resolves to")
    return followed


# ---------------------------------------------------------------------------------------------------------------
# provenance: the commit the analysis was made at
# ---------------------------------------------------------------------------------------------------------------
def git_commit(where: Path) -> str:
    """The checked-out commit of the repository at ``where``, or "unknown (...)".

    A short hash, with "+ local changes" when the tracked files differ from it.
    """
    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", "-C", str(where), *args], capture_output=True, text=True, check=False)

    try:
        head = git("rev-parse", "--short=10", "HEAD")
    except OSError:
        return "unknown (no git)"
    if head.returncode != 0:
        return "unknown (not a git checkout)"
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    return head.stdout.strip() + (" + local changes" if dirty else "")


def write_provenance(out: Path, preset: str, where: Path) -> None:
    """``results/provenance.json``: the preset and the commit the paper's tables and figures were made with."""
    from edqd._io import atomic_write_bytes

    text = json.dumps({"preset": preset, "commit": git_commit(where)}, indent=1) + "\n"
    atomic_write_bytes(Path(out), text.encode())


# ---------------------------------------------------------------------------------------------------------------
# the home page
# ---------------------------------------------------------------------------------------------------------------
def headline(comparison: Path = COMPARISON) -> dict[str, Any] | None:
    """The paper's Table 3 beside ours and the agreement of the pairwise conclusions, from paper_comparison.csv.

    ``{"table3": [(treatment, paper median, ours median)], "agree": k, "of": n, "per_table": [(table, k, n)]}``,
    or None before the comparison exists.
    """
    if not comparison.exists():
        return None
    import pandas as pd

    comp = pd.read_csv(comparison, dtype=str, keep_default_na=False)
    t3 = comp.loc[comp["table"].str.startswith("Table 3") & ~comp["item"].str.contains("single")]
    table3 = [(item.split(":")[0], paper, ours) for item, paper, ours in
              zip(t3["item"], t3["paper"], t3["ours"], strict=True)]
    pairs = comp.loc[~comp["table"].str.startswith("Table 3")]
    per_table = [(str(t), int((sub["agree"] == "yes").sum()), len(sub))
                 for t, sub in pairs.groupby("table", sort=False)]
    return {"table3": table3, "agree": int((pairs["agree"] == "yes").sum()), "of": len(pairs), "per_table": per_table}


def home_page(template: Path, config: Mapping[str, Any], results: Path | None = Path("results")) -> str:
    """The report's home page (reStructuredText), rendered from ``template`` (Jinja2) with the results' numbers.

    The template sees ``config`` (the results' resolved config), ``provenance`` (results/provenance.json, or
    None) and ``headline`` (:func:`headline`, or None); ``results`` None (a report made after a run, before its
    results exist) gives neither. Snakemake renders the page again with its own Jinja, which finds none left.
    """
    import jinja2

    provenance = head = None
    if results is not None:
        prov = results / PROVENANCE.relative_to("results")
        provenance = json.loads(prov.read_text()) if prov.exists() else None
        head = headline(results / COMPARISON.relative_to("results"))
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return env.from_string(template.read_text()).render(config=config, provenance=provenance, headline=head)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m edqd.viz.report --provenance OUT --preset P --repo DIR`` (the workflow's paper_comparison)."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m edqd.viz.report", description=main.__doc__)
    ap.add_argument("--provenance", type=Path, required=True, help="the JSON file to write")
    ap.add_argument("--preset", required=True)
    ap.add_argument("--repo", type=Path, required=True, help="the checkout whose commit to record")
    a = ap.parse_args(argv)
    write_provenance(a.provenance, a.preset, a.repo)
    return 0


if __name__ == "__main__":
    sys.exit(main())
