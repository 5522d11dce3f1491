# The experiment's optimum, then the per-run metrics (docs/metrics.md).
rule optimum:
    input:
        runs=all_runs("run.npz"),
    output:
        "results/optimum.npz",
    log:
        "logs/optimum.log",
    benchmark:
        "benchmarks/workflow/optimum.tsv"
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("optimum"),
    shell:
        "edqd optimum --runs {input.runs} --out {output} > {log} 2>&1"


rule metrics:
    input:
        runs=all_runs("run.npz"),
        histories=all_runs("history.csv"),
        optimum="results/optimum.npz",
    output:
        runs="results/metrics/runs.csv",
        history="results/metrics/n_occ_history.csv",
        maps="results/metrics/maps.npz",
        localmaps="results/metrics/localmaps.csv",
    log:
        "logs/metrics.log",
    benchmark:
        "benchmarks/workflow/metrics.tsv"
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("metrics"),
    shell:
        "edqd metrics --runs {input.runs} --histories {input.histories}"
        " --optimum {input.optimum} --out {output} > {log} 2>&1"
