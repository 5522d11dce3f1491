# The changed-world experiment, the battery (beyond the paper, issue 12; docs/metrics.md, "The battery"): after each
# run one named change at a time (one job per run and change, from the run's final state), then per analysis
# (BATTERY_SCOPES: the target `battery`'s every change, the default target's battery.default_target_changes) the
# metrics, the tests and verdicts, the summary and a figure per change. It reads the runs' files and writes only
# under results/battery/; a (run, change)'s files are the same whichever target asked for them.
rule battery_run:
    input:
        final_state="results/runs/{treatment}/{seed}/final_state.npz",
        run="results/runs/{treatment}/{seed}/run.npz",
        history="results/runs/{treatment}/{seed}/history.csv",
        record="results/runs/{treatment}/{seed}/run.json",
    output:
        **battery_job_outputs(),
    log:
        "logs/battery/{change}/{treatment}/{seed}.log",
    benchmark:
        "benchmarks/battery/{change}/{treatment}/{seed}.tsv"
    conda:
        ENV
    threads: 1
    params:
        run_config=main_run_settings,
        battery=battery_job_settings,
        run_dir=lambda wildcards, input: str(Path(input.run).parent),
        out=battery_outputs,
        generations=BATTERY["generations"],
        deploy="" if BATTERY["deploy"] else "--no-deploy",
        code=source_hash("battery"),
    message:
        "battery_run: {wildcards.treatment} seed {wildcards.seed}, change {wildcards.change} (log: {log})"
    shell:
        "edqd battery --treatment {wildcards.treatment} --seed {wildcards.seed}"
        " --run-dir {params.run_dir:q} --change {wildcards.change} --generations {params.generations}"
        " {params.deploy} --battery-json @{params.battery:q} --config-json @{params.run_config:q}"
        " --out {params.out:q} > {log} 2>&1"


# One analysis and one set of figures per scope: `battery_analyse` and `battery_figures` for the target `battery`,
# `battery_analyse_default_target` and `battery_figures_default_target` for the default target's changes.
for _scope, _changes in BATTERY_SCOPES.items():
    _suffix, _category, _name = wf.battery_scope_names(_scope)

    rule:
        name:
            f"battery_analyse{_suffix}"
        input:
            experiments=battery_files("experiment.json", _changes),
            runs=expand(
                "results/runs/{treatment}/{seed}/{name}",
                treatment=TREATMENTS,
                seed=range(config["seeds"]),
                name=["run.npz", "history.csv", "run.json"],
            ),
        output:
            tables=expand(f"{_scope}/{{t}}.csv", t=BATTERY_TABLES),
            summary=report(
                f"{_scope}/summary.html",
                caption="../report/battery_summary.rst",
                category=_category,
                subcategory="Summary",
                labels={"table": "hypothesis, design, verdicts and result"},
            ),
            tests=report(
                f"{_scope}/tests.html",
                caption="../report/battery_tests.rst",
                category=_category,
                subcategory="Tests",
                labels={"table": "pairwise tests per change"},
            ),
        log:
            f"logs/{_name}_analyse.log",
        benchmark:
            f"benchmarks/workflow/{_name}_analyse.tsv"
        conda:
            ENV
        threads: 1
        params:
            config=battery_analysis_settings(_changes),
            experiments=lambda wildcards, input: [
                str(Path(p).parent) for p in input.experiments
            ],
            code=source_hash("battery-analyse"),
        message:
            f"battery_analyse{_suffix}: metrics, tests, verdicts and summary -> {_scope}/"
        shell:
            "edqd battery-analyse --experiments {params.experiments:q}"
            " --config-json @{params.config:q} --out {output} > {log} 2>&1"

    rule:
        name:
            f"battery_figures{_suffix}"
        input:
            curves=f"{_scope}/curves.csv",
            references=f"{_scope}/references.csv",
        output:
            png=[
                report(
                    f"{_scope}/figures/{change}.png",
                    caption="../report/battery_figure.rst",
                    category=_category,
                    subcategory="Figures",
                    labels={"change": change},
                )
                for change in _changes
            ],
            pdf=expand(f"{_scope}/figures/{{c}}.pdf", c=_changes),
        log:
            f"logs/{_name}_figures.log",
        benchmark:
            f"benchmarks/workflow/{_name}_figures.tsv"
        conda:
            ENV
        threads: 1
        params:
            config=battery_figures_settings,
            code=source_hash("battery-figures"),
        message:
            f"battery_figures{_suffix}: fitness around each change, online and deployed -> {_scope}/figures/"
        shell:
            "edqd battery-figures --curves {input.curves} --references {input.references}"
            " --config-json @{params.config:q} --out {output} > {log} 2>&1"
