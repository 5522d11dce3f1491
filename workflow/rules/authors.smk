# The authors' arm (issue 33 item 3; docs/authors-arm.md), target `authors`, not part of `all`: the authors' code
# (a checkout the user names: --config authors_code=PATH) built once, run headless for each treatment and seed at
# full length with only gRandomSeed changed, its logs converted into our authors files and one per-run table.
# It writes only under results/authors_code/ and results/metrics/authors_code_runs.csv.
rule authors_build:
    input:
        makefile=authors_makefile,
    output:
        "results/authors_code/build.json",
    log:
        "logs/authors_code/build.log",
    conda:
        ENV
    threads: 1
    params:
        code=authors_checkout,
        setup=str(Path(workflow.basedir) / "scripts" / "setup-authors.sh"),
    message:
        "authors_build: make in the authors' checkout (log: {log})"
    shell:
        "edqd authors-build --code {params.code:q} --setup {params.setup:q} --out {output} > {log} 2>&1"


rule authors_run:
    input:
        build="results/authors_code/build.json",
    output:
        run="results/authors_code/{treatment}/{seed}/authors_run.json",
        logs=directory("results/authors_code/{treatment}/{seed}/logs"),
    log:
        "logs/authors_code/{treatment}/{seed}/run.log",
    wildcard_constraints:
        treatment=AUTHORS_TREATMENTS,
    conda:
        ENV
    threads: 1
    params:
        code=authors_checkout,
        out=lambda wildcards, output: str(Path(output.run).parent),
    message:
        "authors_run: {wildcards.treatment} seed {wildcards.seed} with the authors' code, 1005 generations (log: {log})"
    shell:
        "edqd authors-run --code {params.code:q} --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --out {params.out:q} > {log} 2>&1"


rule authors_convert:
    input:
        run="results/authors_code/{treatment}/{seed}/authors_run.json",
        logs="results/authors_code/{treatment}/{seed}/logs",
    output:
        record="results/authors_code/{treatment}/{seed}/authors.npz",
        history="results/authors_code/{treatment}/{seed}/authors_history.csv",
        eog="results/authors_code/{treatment}/{seed}/authors_eog.npz",
    log:
        "logs/authors_code/{treatment}/{seed}/convert.log",
    wildcard_constraints:
        treatment=AUTHORS_TREATMENTS,
    conda:
        ENV
    threads: 1
    params:
        generations=AUTHORS["authors_generations"],
        out=lambda wildcards, output: str(Path(output.record).parent),
        code=source_hash("authors-convert"),
    message:
        "authors_convert: {wildcards.treatment} seed {wildcards.seed}, the authors' logs into our files"
    shell:
        "edqd authors-convert --run-dir {input.logs:q} --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --generations {params.generations} --out {params.out:q} > {log} 2>&1"


rule authors_code_metrics:
    input:
        records=authors_files("authors.npz"),
        histories=authors_files("authors_history.csv"),
        eog=authors_files("authors_eog.npz"),
    output:
        "results/metrics/authors_code_runs.csv",
    log:
        "logs/authors_code/metrics.log",
    conda:
        ENV
    threads: 1
    params:
        runs=lambda wildcards, input: [str(Path(p).parent) for p in input.records],
        code=source_hash("authors-code-metrics"),
    message:
        "authors_code_metrics: the authors' measurements of every run of the authors' code"
    shell:
        "edqd authors-code-metrics --runs {params.runs:q} --out {output} > {log} 2>&1"


# The arm beside our runs at the same N and length, both under the authors' definition (edqd.analysis._authors_arm).
rule authors_compare:
    input:
        arm="results/metrics/authors_code_runs.csv",
        runs=authors_our_runs("run.npz"),
        authors=authors_our_runs("authors.npz"),
    output:
        AUTHORS_COMPARISON,
    log:
        "logs/authors_code/compare.log",
    conda:
        ENV
    threads: 1
    params:
        runs=lambda wildcards, input: [str(Path(p).parent) for p in input.runs],
        code=source_hash("authors-compare"),
    message:
        "authors_compare: the authors' code's runs beside ours at the same N (log: {log})"
    shell:
        "edqd authors-compare --arm {input.arm} --runs {params.runs:q} --out {output} > {log} 2>&1"
