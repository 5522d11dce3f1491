# EDQD (Hart, Steyven & Paechter, GECCO 2018): 5 treatments x 31 seeds, the paper's metrics, statistics,
# figures and tables. Usage (README; profiles/default is loaded by itself):
#   snakemake --cores 2 --config preset=smoke
#   snakemake --report reports/report.html   (of the results as they are: it reads their config)
#   snakemake --cores 2 ablation   (the fidelity ablation, docs/fidelity.md §3)
#   snakemake --cores 2 battery    (the battery of changed worlds, docs/metrics.md "The battery")
#   snakemake --cores 2 authors --config authors_code=PATH   (the authors' own code, docs/authors-arm.md)
# The default target includes the battery's battery.default_target_changes (vanish) and the animations of the report.
configfile: "config.yaml"


# The report's home page (workflow/report/workflow.rst) is written from the results: workflow/rules/report.smk.
include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/metrics.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/ablation.smk"
include: "workflow/rules/battery.smk"
include: "workflow/rules/authors.smk"


# Each target has a message: Snakemake prints it in place of the target's whole input list (hundreds of paths).
rule all:
    default_target: True
    input:
        get_final_output(),
    message:
        "all: the default target is complete; its report: snakemake --report reports/report.html"


# The paper's part of `all` (its figures, tables, the comparison with the paper), for an early report.
rule paper:
    input:
        get_paper_output(),
    message:
        "paper: the paper's runs, figures and tables are complete"


# Not part of `all`: the quick preset as the authors' code behaves and as the paper's text reads (config.yaml).
rule ablation:
    input:
        get_ablation_output(),
    message:
        "ablation: the fidelity ablation is complete -> results/ablation/comparison.html"


# Every change of the battery after every run (config.yaml, `battery:`); `all` has battery.default_target_changes.
rule battery:
    input:
        get_battery_output(),
    message:
        "battery: the battery of changed worlds is complete -> results/battery/summary.html"


# Not part of `all`: the authors' code (a checkout named with --config authors_code=PATH) through our analysis.
rule authors:
    input:
        get_authors_output(),
    message:
        "authors: the authors' code's runs converted (results/metrics/authors_code_runs.csv) and beside ours at the "
        "same N (results/authors_code/tables/comparison.html)"
