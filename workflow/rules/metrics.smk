# The experiment's optimum, then the per-run metrics (docs/metrics.md); {arm} as in simulate.smk.
rule optimum:
    input:
        runs=all_runs("run.npz"),
    output:
        "results/{arm}optimum.npz",
    log:
        "logs/{arm}optimum.log",
    benchmark:
        "benchmarks/workflow/{arm}optimum.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("optimum"),
    message:
        "optimum: {wildcards.arm}the best fitness of every cell over all runs"
    shell:
        "edqd optimum --runs {input.runs} --out {output} > {log} 2>&1"


rule metrics:
    input:
        runs=all_runs("run.npz"),
        histories=all_runs("history.csv"),
        records=all_runs("run.json"),  # what each history.csv must be (checked by the reader)
        optimum="results/{arm}optimum.npz",
    output:
        runs="results/{arm}metrics/runs.csv",
        history="results/{arm}metrics/n_occ_history.csv",
        maps="results/{arm}metrics/maps.npz",
        localmaps="results/{arm}metrics/localmaps.csv",
    log:
        "logs/{arm}metrics.log",
    benchmark:
        "benchmarks/workflow/{arm}metrics.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("metrics"),
    message:
        "metrics: {wildcards.arm}n_occ, precision and the maps of every run"
    shell:
        "edqd metrics --runs {input.runs} --histories {input.histories}"
        " --optimum {input.optimum} --out {output} > {log} 2>&1"
