"""The generated parts of docs/reproduction.md, from a finished workflow's results/ and benchmarks/.

Prints Markdown: the paper's Table 3 beside ours, every pairwise conclusion of Tables 2, 4 and 5 beside ours,
the battery's table and verdict per change (the target `battery`'s, else the default target's changes), the
authors' arm beside our runs (the target `authors`, where it has run), and the job times from Snakemake's benchmark
files. With --figures DIR it also writes small copies (half size) of the
paper's figures and the battery's figures into DIR.

    python scripts/reproduction_record.py [--root .] [--figures docs/figures] > /tmp/record.md
"""

from __future__ import annotations

import argparse
import html
import re
from pathlib import Path

import pandas as pd

from edqd._usage import parse_usage

FIGURES = ["n_occ_violin", "n_occ_generations", "expressed_map_occupancy", "expressed_map_fitness",
           "precision_localmap_violin", "swarm_map_fitness", "precision_swarm_map_violin"]
BATTERY = "results/battery"
DEFAULT_TARGET = "results/battery/default_target"
AUTHORS_ARM = "results/authors_code/tables"
"""The target `authors`' comparison (`edqd authors-compare`): arm_runs.csv and arm_pairs.csv."""
"""The default target's analysis of the battery (edqd.workflow.DEFAULT_TARGET_DIR)."""
ALPHA = 0.05
"""config.yaml's analysis.alpha: the level of the battery's verdicts (their family's Holm adjustment)."""


def md_table(df: pd.DataFrame) -> str:
    """A DataFrame as a Markdown table, its cells as they print."""
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def table3(comp: pd.DataFrame) -> str:
    """Table 3 (numBehaviours): the paper's single run and median beside ours, one row per treatment."""
    t3 = comp.loc[comp["table"].str.startswith("Table 3")].copy()
    t3["treatment"] = t3["item"].str.split(":").str[0]
    t3["kind"] = t3["item"].str.contains("single").map({True: "single", False: "median"})
    wide = t3.pivot_table(index="treatment", columns="kind", values=["paper", "ours"], aggfunc="first", sort=False)
    out = pd.DataFrame({
        "treatment": wide.index,
        "paper: single run": wide[("paper", "single")].to_numpy(),
        "ours: drawn run (seed 0)": wide[("ours", "single")].to_numpy(),
        "paper: median of 30": wide[("paper", "median")].to_numpy(),
        "ours: median of 30": wide[("ours", "median")].to_numpy(),
    })
    return md_table(out)


def pairs(comp: pd.DataFrame) -> str:
    """Every pairwise conclusion of Tables 2, 4 and 5, the paper's beside ours, with a count per table."""
    rows = comp.loc[~comp["table"].str.startswith("Table 3")].copy()
    rows["agree"] = rows["agree"].map({"yes": "✓", "no": "✗"}).fillna("")
    parts = []
    for table, sub in rows.groupby("table", sort=False):
        n, k = len(sub), int((sub["agree"] == "✓").sum())
        parts.append(f"**{table}**: {k} of {n} conclusions agree.\n\n"
                     + md_table(sub[["item", "paper", "ours", "agree"]].rename(
                         columns={"item": "pair", "paper": "paper", "ours": "ours", "agree": "agree"})))
    return "\n\n".join(parts)


def result_paragraph(summary: Path) -> str:
    """The "Result" paragraph of an experiment's summary page, as plain text ("" if it has none)."""
    para = re.search(r"<h4>Result</h4><p>(.*?)</p>", summary.read_text(), re.S)
    return html.unescape(para.group(1)) if para else ""


def battery(root: Path, folder: str = BATTERY) -> str:
    """The battery: medians per change and treatment with the verdicts, deployed vs online, the winning cells.

    Then the result paragraph of its summary. The verdicts and the cell table come from
    edqd.analysis.battery_results (the rule the report uses), not from here.
    """
    from edqd.analysis import battery_results as br

    d = root / folder
    m = pd.read_csv(d / "metrics.csv")
    refs = pd.read_csv(d / "references.csv").set_index("change")["reference"]
    order = list(dict.fromkeys(m["change"]))
    # the verdicts read the primary family only (issue 34), by the report's rule
    primary = br.primary_family(m, list(dict.fromkeys(m["treatment"])), ALPHA, order)
    v = br.verdicts(primary, order)
    cols = {"top10_relative_auc": "top 10 % after / before (primary)",
            "relative_fitness_after_change": "after / before", "fraction_after_change": "after / reference",
            "auc": "area (online)", "library_best_fraction": "library best / reference",
            "deployed_auc": "area (deployed)", "deploy_gain_auc": "gain of deploying"}
    g = m.groupby(["change", "treatment"], sort=False)
    out = g[list(cols)].median().reset_index()
    for c in cols:
        out[c] = out[c].map(lambda x: f"{x:.2f}")
    rec = g["recovered"].sum().to_numpy().astype(int)
    out.insert(5, "runs recovered", [f"{r}/{n}" for r, n in zip(rec, g.size().to_numpy(), strict=True)])
    out.insert(1, "verdict", out["change"].map(v))
    out.insert(1, "reference", out["change"].map(lambda c: f"{refs.get(c, float('nan')):.2f}"))
    parts = ["The verdicts' family (per change, each EDQD variant against mEDEA-fps on the primary metric, Holm over "
             f"all {len(primary)} rows together; A12 = P(variant > mEDEA-fps) with its BCa 95 % interval):\n\n"
             + md_table(primary_rows(primary, v)),
             "Medians per change and treatment (fractions of the change's reference unless named):\n\n"
             + md_table(out.rename(columns=cols))]
    deploy = pd.read_csv(d / "deploy.csv")
    for c in ("median_online_auc", "median_deployed_auc", "median_gain"):
        deploy[c] = deploy[c].map(lambda x: f"{x:.3f}")
    for c in ("p", "p_holm"):
        deploy[c] = deploy[c].map(lambda x: f"{x:.3g}")
    parts.append("The library deployed against online adaptation of the same runs (`deploy.csv`, Wilcoxon "
                 "signed-rank of the paired areas, Holm over the table):\n\n" + md_table(deploy))
    cells = br.cell_table(m, order)
    if len(cells):
        parts.append("Where the library's winning genome lies (`cells.csv`; EDQD variants):\n\n"
                     + md_table(cells.round(3)))
    text = result_paragraph(d / "summary.html")
    if text:
        parts.append("> " + text)
    return "\n\n".join(parts)


def primary_rows(primary: pd.DataFrame, verdicts: dict[str, str]) -> pd.DataFrame:
    """The family's rows as the record prints them: medians, A12 [interval], p, Holm's p, the side favoured."""
    return pd.DataFrame({
        "change": primary["change"], "verdict": primary["change"].map(verdicts), "variant": primary["variant"],
        "median variant": primary["median_variant"].map(lambda x: f"{x:.3f}"),
        "median mEDEA-fps": primary["median_baseline"].map(lambda x: f"{x:.3f}"),
        "A12 [95 % CI]": [f"{a:.2f} [{lo:.2f}, {hi:.2f}]" for a, lo, hi in
                          zip(primary["a12"], primary["a12_low"], primary["a12_high"], strict=True)],
        "p": primary["p"].map(lambda x: f"{x:.2g}"), "p (Holm)": primary["p_holm"].map(lambda x: f"{x:.2g}"),
        "favours": primary["favours"].replace("", "none")})


def _num(v: float) -> str:
    """A table's value as the record quotes it: whole numbers whole, others to three decimals."""
    return str(int(v)) if float(v).is_integer() else f"{round(float(v), 3):g}"


def _interval(mid: float, low: float, high: float) -> str:
    return f"{_num(mid)} [{_num(low)}, {_num(high)}]"


def authors_arm(root: Path) -> str:
    """The authors' code beside our runs at the same N: each measure's distributions, then the paper's pairs."""
    runs = pd.read_csv(root / AUTHORS_ARM / "arm_runs.csv")
    pairs_ = pd.read_csv(root / AUTHORS_ARM / "arm_pairs.csv")
    n = sorted(set(runs["n_ours"]) | set(runs["n_authors"]))
    head = (f"Runs per treatment: {', '.join(map(str, n))} (our seeds 0..N-1 beside the authors' gRandomSeed "
            "0..N-1). A12 is ours against the authors' code, with its BCa 95 % interval; Holm over all rows.")
    per_run = pd.DataFrame({
        "measure": runs["measure"], "treatment": runs["treatment"],
        "paper (Table 3)": runs["paper_median"].map(lambda v: "" if pd.isna(v) else _num(v)),
        "ours: median [q1, q3]": [_interval(*r) for r in runs[["median_ours", "q1_ours", "q3_ours"]].to_numpy()],
        "authors' code": [_interval(*r) for r in runs[["median_authors", "q1_authors", "q3_authors"]].to_numpy()],
        "A12 [95 %]": [_interval(*r) for r in runs[["a12", "a12_low", "a12_high"]].to_numpy()],
        "p": runs["p"].map(lambda v: f"{v:.2g}"), "Holm p": runs["p_holm"].map(lambda v: f"{v:.2g}"),
    })

    def side(who: str) -> list[str]:
        return [f"{d} {_interval(a, lo, hi)}" for d, a, lo, hi in
                pairs_[[f"{who}_direction", f"{who}_a12", f"{who}_a12_low", f"{who}_a12_high"]].to_numpy()]

    paper = [f"{d} {_num(a)}" if not pd.isna(a) else f"{d} 0.5 ± {_num(dist)}" for d, a, dist in
             pairs_[["paper_direction", "paper_a12", "paper_a12_distance"]].to_numpy()]
    per_pair = pd.DataFrame({
        "table": pairs_["table"].str.split(" ").str[:2].str.join(" "), "measure": pairs_["measure"],
        "pair": pairs_["treatment_a"] + " vs " + pairs_["treatment_b"], "paper: A12 implied": paper,
        "ours: A12 [95 %]": side("ours"), "authors' code": side("authors"),
        "ours minus theirs": [_interval(*r) for r in
                          pairs_[["a12_difference", "difference_low", "difference_high"]].to_numpy()],
    })
    return (head + "\n\n**Each measure (arm_runs.csv)**\n\n" + md_table(per_run)
            + "\n\n**The paper's pairs on the A12 scale (arm_pairs.csv)**: the direction of the paper's test chain "
            "and A12 with its interval.\n\n" + md_table(per_pair))


def timings(root: Path) -> str:
    """Job times per rule from Snakemake's benchmark files, CPU time and peak memory from each job's log.

    A job's log ends with its own totals (edqd._usage); a log without that line (an older edqd) falls back on the
    benchmark file's sampled ``cpu_time`` and ``max_rss``, which miss up to a job's last 30 s. The ablation is left
    out.

    ``mean_load`` is CPU time over wall time (1.0: a whole core per job); jobs below it waited for a core.
    A simulation stopped and started again resumes from its checkpoint (its log says "resumed"), so its
    benchmark holds only the rest of the run: ``resumed`` counts those, and the medians and the maximum leave
    them out (the totals keep them: that time was spent).
    """
    rows = []
    for f in sorted((root / "benchmarks").rglob("*.tsv")):
        rel = f.relative_to(root / "benchmarks").parts
        rule = rel[0] if rel[0] not in ("workflow",) else Path(rel[1]).stem if len(rel) == 2 else rel[1]
        if rel[0] == "ablation":
            continue
        s = pd.read_csv(f, sep="\t")
        log = root / "logs" / Path(*rel).with_suffix(".log")
        text = log.read_text(errors="replace") if log.is_file() else ""
        own = parse_usage(text)  # the job's own totals (edqd._usage); Snakemake's samples miss its last seconds
        rows.append({"rule": rule, "s": float(s["s"].iloc[0]),
                     "cpu_s": own["cpu_s"] if own else float(s["cpu_time"].iloc[0]),
                     "max_rss_mb": own["max_rss_mib"] if own else float(s["max_rss"].iloc[0]),
                     "resumed": " resumed " in text})
    df = pd.DataFrame(rows)
    whole = df.loc[~df["resumed"]].groupby("rule", sort=False).agg(
        median_s=("s", "median"), max_s=("s", "max"), median_cpu_s=("cpu_s", "median"))
    agg = df.groupby("rule", sort=False).agg(jobs=("s", "size"), resumed=("resumed", "sum"), total_s=("s", "sum"),
                                             cpu_total_s=("cpu_s", "sum"), max_rss_mb=("max_rss_mb", "max"))
    agg = agg.join(whole)[["jobs", "resumed", "total_s", "median_s", "max_s", "cpu_total_s", "median_cpu_s",
                           "max_rss_mb"]]
    agg["mean_load"] = agg["cpu_total_s"] / agg["total_s"]
    agg = agg.sort_values("total_s", ascending=False).reset_index()
    for c in ("total_s", "median_s", "max_s", "cpu_total_s", "median_cpu_s", "max_rss_mb"):
        agg[c] = agg[c].map(lambda x: f"{x:.1f}")
    agg["mean_load"] = agg["mean_load"].map(lambda x: f"{x:.2f}")
    return md_table(agg)


def small_figures(root: Path, dest: Path) -> list[Path]:
    """Half-size copies of the paper's and the battery's figures in ``dest``; the files written."""
    from PIL import Image

    dest.mkdir(parents=True, exist_ok=True)
    written = []
    shown = BATTERY if (root / BATTERY / "metrics.csv").exists() else DEFAULT_TARGET
    battery_figures = sorted(p.stem for p in (root / shown / "figures").glob("*.png"))
    for folder, names, prefix in (("results/figures", FIGURES, "full_"),
                                  (f"{shown}/figures", battery_figures, "full_battery_")):
        for name in names:
            src = root / folder / f"{name}.png"
            if not src.exists():
                continue
            im = Image.open(src)
            im = im.resize((im.width // 2, im.height // 2), Image.LANCZOS)
            out = dest / f"{prefix}{name}.png"
            im.save(out, optimize=True)
            written.append(out)
    return written


def main() -> None:
    """Print the record's generated parts as Markdown (and write the small figures with --figures)."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", type=Path, default=Path("."))
    ap.add_argument("--figures", type=Path, default=None)
    args = ap.parse_args()
    comparison = args.root / "results/tables/paper_comparison.csv"
    if comparison.exists():  # each part from what has run (the battery is a target of its own)
        comp = pd.read_csv(comparison)
        print("## Table 3 (numBehaviours): n_occ\n\n" + table3(comp) + "\n")
        print("## The pairwise conclusions (Tables 2, 4, 5)\n\n" + pairs(comp) + "\n")
    if (args.root / BATTERY / "metrics.csv").exists():  # the target `battery`: every change
        print("## The battery\n\n" + battery(args.root) + "\n")
    elif (args.root / DEFAULT_TARGET / "metrics.csv").exists():  # the default target's changes (vanish)
        print("## The battery (the default target's changes)\n\n" + battery(args.root, DEFAULT_TARGET) + "\n")
    if (args.root / AUTHORS_ARM / "arm_runs.csv").exists():  # the optional target `authors`
        print("## The authors' arm (results/authors_code/tables/)\n\n" + authors_arm(args.root) + "\n")
    print("## Job times (benchmarks/)\n\n" + timings(args.root) + "\n")
    if args.figures:
        for p in small_figures(args.root, args.figures):
            print(f"<!-- wrote {p} -->")


if __name__ == "__main__":
    main()
