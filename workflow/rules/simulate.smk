# One run of one treatment and seed (edqd run): run.npz and history.csv (README, "One run"), run.json (the
# record of history.csv's rows and hash, which every reader of it checks), the authors' measurements authors.npz
# and authors_history.csv (edqd.authors_record, docs/metrics.md), and final_state.npz, the state before the
# final generation, from which the battery's changed worlds and the report's animations replay the final lifetime
# exactly.
# {arm} is empty for the main workflow and ablation/{reading}/ for the fidelity ablation (common.smk).
rule simulate:
    output:
        run="results/{arm}runs/{treatment}/{seed}/run.npz",
        history="results/{arm}runs/{treatment}/{seed}/history.csv",
        record="results/{arm}runs/{treatment}/{seed}/run.json",
        authors="results/{arm}runs/{treatment}/{seed}/authors.npz",
        authors_history="results/{arm}runs/{treatment}/{seed}/authors_history.csv",
        final_state="results/{arm}runs/{treatment}/{seed}/final_state.npz",
    log:
        "logs/{arm}simulate/{treatment}/{seed}.log",
    benchmark:
        "benchmarks/{arm}simulate/{treatment}/{seed}.tsv"
    priority: PRIORITY["simulate"]
    conda:
        ENV
    threads: 1
    params:
        run_config=run_settings,
        out=run_dir,
        code=source_hash("run"),
    message:
        "simulate: {wildcards.arm}{wildcards.treatment} seed {wildcards.seed} (progress: {log})"
    shell:
        "edqd run --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --config-json @{params.run_config:q} --out {params.out:q} > {log} 2>&1"
