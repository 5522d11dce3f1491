# EDQD (Hart, Steyven & Paechter, GECCO 2018): 5 treatments x 30 seeds, the paper's metrics, statistics,
# figures and tables. Usage (README):
#   snakemake --workflow-profile workflow/profiles/default --config preset=smoke
#   snakemake --report reports/report.html
configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/metrics.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        get_final_output(),
