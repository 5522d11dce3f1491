# The battery of changed worlds (beyond the paper, issue 12; docs/metrics.md, "The battery"), target `battery`:
# after each run every named change in turn (one job per run, each change from the run's final state), then the
# metrics, the tests and verdicts, the summary and a figure per change. It reads the runs' files and writes only
# under results/battery/.
rule battery_run:
    input:
        final_state="results/runs/{treatment}/{seed}/final_state.npz",
        run="results/runs/{treatment}/{seed}/run.npz",
        history="results/runs/{treatment}/{seed}/history.csv",
        record="results/runs/{treatment}/{seed}/run.json",
    output:
        adaptation=battery_outputs("adaptation.csv"),
        library=battery_outputs("library.csv"),
        deployed=battery_outputs("deployed.csv") if BATTERY["deploy"] else [],
        meta=battery_outputs("experiment.json"),
    log:
        "logs/battery/{treatment}/{seed}.log",
    benchmark:
        "benchmarks/battery/{treatment}/{seed}.tsv"
    conda:
        ENV
    threads: 1
    params:
        run_config=main_run_settings,
        battery=battery_job_settings,
        run_dir=lambda wildcards, input: str(Path(input.run).parent),
        out=battery_out_dirs,
        changes=BATTERY_CHANGES,
        generations=BATTERY["generations"],
        deploy="" if BATTERY["deploy"] else "--no-deploy",
        code=source_hash("battery"),
    message:
        "battery_run: {wildcards.treatment} seed {wildcards.seed}, every change of the battery (log: {log})"
    shell:
        "edqd battery --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --run-dir {params.run_dir:q} --change {params.changes} --generations {params.generations}"
        " {params.deploy} --battery-json @{params.battery:q} --config-json @{params.run_config:q}"
        " --out {params.out:q} > {log} 2>&1"


rule battery_analyse:
    input:
        experiments=battery_files("experiment.json"),
        runs=expand(
            "results/runs/{treatment}/{seed}/{name}",
            treatment=TREATMENTS,
            seed=range(config["seeds"]),
            name=["run.npz", "history.csv", "run.json"],
        ),
    output:
        tables=expand("results/battery/{t}.csv", t=BATTERY_TABLES),
        summary=report(
            "results/battery/summary.html",
            caption="../report/battery_summary.rst",
            category="Battery",
            subcategory="Summary",
            labels={"table": "hypothesis, design, verdicts and result"},
        ),
        tests=report(
            "results/battery/tests.html",
            caption="../report/battery_tests.rst",
            category="Battery",
            subcategory="Tests",
            labels={"table": "pairwise tests per change"},
        ),
    log:
        "logs/battery_analyse.log",
    benchmark:
        "benchmarks/workflow/battery_analyse.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=battery_analysis_settings,
        experiments=lambda wildcards, input: [
            str(Path(p).parent) for p in input.experiments
        ],
        code=source_hash("battery-analyse"),
    message:
        "battery_analyse: metrics, tests, verdicts and summary -> results/battery/"
    shell:
        "edqd battery-analyse --experiments {params.experiments:q}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"


rule battery_figures:
    input:
        curves="results/battery/curves.csv",
        references="results/battery/references.csv",
    output:
        png=[
            report(
                f"results/battery/figures/{change}.png",
                caption="../report/battery_figure.rst",
                category="Battery",
                subcategory="Figures",
                labels={"change": change},
            )
            for change in BATTERY_CHANGES
        ],
        pdf=expand("results/battery/figures/{c}.pdf", c=BATTERY_CHANGES),
    log:
        "logs/battery_figures.log",
    benchmark:
        "benchmarks/workflow/battery_figures.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=battery_figures_settings,
        code=source_hash("battery-figures"),
    message:
        "battery_figures: fitness around each change, online and deployed -> results/battery/figures/"
    shell:
        "edqd battery-figures --curves {input.curves} --references {input.references}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"
