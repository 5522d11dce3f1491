# The robustness experiment (docs/metrics.md, "Robustness"): after each run one token colour vanishes; online
# adaptation and library reuse per run and change, then the metrics, the paper's test chain, figures and the
# report's section. It reads the runs' files and writes only under results/robustness/.
rule robustness:
    input:
        final_state="results/runs/{treatment}/{seed}/final_state.npz",
        run="results/runs/{treatment}/{seed}/run.npz",
        history="results/runs/{treatment}/{seed}/history.csv",
        record="results/runs/{treatment}/{seed}/run.json",
    output:
        adaptation="results/robustness/{change}/{treatment}/{seed}/adaptation.csv",
        library="results/robustness/{change}/{treatment}/{seed}/library.csv",
        meta="results/robustness/{change}/{treatment}/{seed}/experiment.json",
    log:
        "logs/robustness/{change}/{treatment}/{seed}.log",
    benchmark:
        "benchmarks/robustness/{change}/{treatment}/{seed}.tsv"
    conda:
        ENV
    threads: 1
    params:
        run_config=main_run_settings,
        run_dir=lambda wildcards, input: str(Path(input.run).parent),
        out=lambda wildcards, output: str(Path(output.meta).parent),
        generations=lookup(dpath="robustness/generations", within=config),
        move=lambda wildcards: (
            "--move-to-other" if config["robustness"]["move_to_other"] else ""
        ),
        code=source_hash("robustness"),
    message:
        "robustness: {wildcards.treatment} seed {wildcards.seed}, {wildcards.change} tokens vanish (log: {log})"
    shell:
        "edqd robustness --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --run-dir {params.run_dir:q} --vanish {wildcards.change} --generations {params.generations}"
        " {params.move} --config-json @{params.run_config:q} --out {params.out:q} > {log} 2>&1"


rule robustness_analyse:
    input:
        experiments=robustness_files("experiment.json"),
        adaptation=robustness_files("adaptation.csv"),
        library=robustness_files("library.csv"),
        runs=expand(
            "results/runs/{treatment}/{seed}/{name}",
            treatment=TREATMENTS,
            seed=range(config["seeds"]),
            name=["run.npz", "history.csv", "run.json"],
        ),
    output:
        metrics="results/robustness/metrics.csv",
        curves="results/robustness/curves.csv",
        stats="results/robustness/stats.csv",
        summary=report(
            "results/robustness/summary.html",
            caption="../report/robustness_summary.rst",
            category="Robustness",
            subcategory="Summary",
            labels={"table": "hypothesis, design and result"},
        ),
        tables=[
            report(
                f"results/robustness/{metric}.html",
                caption="../report/robustness_table.rst",
                category="Robustness",
                subcategory="Tests",
                labels={"table": metric},
            )
            for metric in ROBUSTNESS_METRICS
        ],
    log:
        "logs/robustness_analyse.log",
    benchmark:
        "benchmarks/workflow/robustness_analyse.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=robustness_analysis_settings,
        experiments=lambda wildcards, input: [
            str(Path(p).parent) for p in input.experiments
        ],
        code=source_hash("robustness-analyse"),
    message:
        "robustness_analyse: metrics, tests and summary -> results/robustness/"
    shell:
        "edqd robustness-analyse --experiments {params.experiments:q}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"


rule robustness_figures:
    input:
        metrics="results/robustness/metrics.csv",
        curves="results/robustness/curves.csv",
    output:
        png=[
            report(
                f"results/robustness/{figure}.png",
                caption=f"../report/robustness_{figure}.rst",
                category="Robustness",
                subcategory="Figures",
                labels={"figure": figure},
            )
            for figure in ROBUSTNESS_FIGURES
        ],
        pdf=expand("results/robustness/{figure}.pdf", figure=ROBUSTNESS_FIGURES),
    log:
        "logs/robustness_figures.log",
    benchmark:
        "benchmarks/workflow/robustness_figures.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=robustness_figures_settings,
        code=source_hash("robustness-figures"),
    message:
        "robustness_figures: fitness around the change, recovery, library best -> results/robustness/"
    shell:
        "edqd robustness-figures --metrics {input.metrics} --curves {input.curves}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"
