# The experiment's optimum, then the per-run metrics (docs/metrics.md); {arm} as in simulate.smk, {view} one
# measurement definition at one run count (common.smk, edqd.analysis._definitions): today's ("") and n31/ here,
# the authors' definition (authors/, n31/authors/) in authors_metrics.
rule optimum:
    input:
        runs=all_runs("run.npz"),
    output:
        "results/{arm}{view}optimum.npz",
    log:
        "logs/{arm}{view}optimum.log",
    benchmark:
        "benchmarks/workflow/{arm}{view}optimum.tsv"
    wildcard_constraints:
        view="(n[0-9]+/)?",
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("optimum"),
    message:
        "optimum: {wildcards.arm}{wildcards.view}the best fitness of every cell over all runs"
    shell:
        "edqd optimum --runs {input.runs} --out {output} > {log} 2>&1"


rule metrics:
    input:
        runs=all_runs("run.npz"),
        histories=all_runs("history.csv"),
        records=all_runs("run.json"),  # what each history.csv must be (checked by the reader)
        optimum="results/{arm}{view}optimum.npz",
    output:
        runs="results/{arm}{view}metrics/runs.csv",
        history="results/{arm}{view}metrics/n_occ_history.csv",
        maps="results/{arm}{view}metrics/maps.npz",
        localmaps="results/{arm}{view}metrics/localmaps.csv",
    log:
        "logs/{arm}{view}metrics.log",
    benchmark:
        "benchmarks/workflow/{arm}{view}metrics.tsv"
    wildcard_constraints:
        view="(n[0-9]+/)?",
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("metrics"),
    message:
        "metrics: {wildcards.arm}{wildcards.view}n_occ, precision and the maps of every run"
    shell:
        "edqd metrics --runs {input.runs} --histories {input.histories}"
        " --optimum {input.optimum} --out {output} > {log} 2>&1"


# runs.csv under the authors' measurement definition (edqd.analysis._definitions: the eog n_occ, the elite map,
# the optimum (elite) over exactly the view's runs); the same stats and tables follow.
rule authors_metrics:
    input:
        runs=all_runs("run.npz"),
        authors=all_runs("authors.npz"),
        authors_histories=all_runs("authors_history.csv"),
    output:
        "results/{view}metrics/runs.csv",
    log:
        "logs/{view}metrics.log",
    benchmark:
        "benchmarks/workflow/{view}metrics.tsv"
    wildcard_constraints:
        view="(n[0-9]+/)?authors/",
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        code=source_hash("authors-metrics"),
    message:
        "authors_metrics: {wildcards.view}n_occ and precision of every run as the authors' logs measure them"
    shell:
        "edqd authors-metrics --runs {input.runs} --out {output} > {log} 2>&1"
