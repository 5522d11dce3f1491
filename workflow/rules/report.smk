# What the HTML report shows besides the figures and tables: the paper beside ours, and the config used.

# The report's home page, written from the results it shows (edqd.viz.report.home_page: their config, the commit
# of their comparison with the paper, the headline) into .snakemake/, since Snakemake's own template sees only
# the command line's config.
if report_of_results.reporting() or "--report-after-run" in sys.argv:
    REPORT_HOME = Path(".snakemake/edqd/report_home.rst").resolve()
    REPORT_HOME.parent.mkdir(parents=True, exist_ok=True)
    REPORT_HOME.write_text(
        report_of_results.home_page(
            Path(workflow.basedir) / "workflow/report/workflow.rst",
            config,
            Path("results") if report_of_results.reporting() else None,
        )
    )
    workflow.report(str(REPORT_HOME))


rule paper_comparison:
    input:
        metrics="results/metrics/runs.csv",
        stats=expand("results/stats/{name}.csv", name=STATS),
    output:
        html=report(
            "results/tables/paper_comparison.html",
            caption="../report/paper_comparison.rst",
            category="Paper comparison",
            labels={"table": "Tables 2-5: paper vs ours"},
        ),
        z=report(
            "results/tables/paper_z.html",
            caption="../report/paper_z.rst",
            category="Paper comparison",
            labels={"table": "Tables 2, 4, 5: p on one z scale"},
        ),
        other=expand(
            "results/tables/{table}.{ext}", table=COMPARISON_TABLES, ext=["csv", "tex"]
        ),
        provenance="results/provenance.json",
    log:
        "logs/paper_comparison.log",
    benchmark:
        "benchmarks/workflow/paper_comparison.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=tables_settings,
        code=source_hash("tables"),
        preset=lookup(dpath="preset", within=config),
    message:
        "paper_comparison: the paper's tables beside ours -> results/tables/paper_comparison.html, paper_z.html"
    # provenance.json: the preset, and the commit of the checkout it runs in (the working directory), for the
    # report's home page (edqd.viz.report)
    shell:
        "edqd tables --metrics {input.metrics} --stats {input.stats}"
        " --config-json @{params.config:q} --out {output.html} {output.z} {output.other} > {log} 2>&1"
        " && python -m edqd.viz.report --provenance {output.provenance:q} --preset {params.preset:q}"
        " --repo . >> {log} 2>&1"


# The paper's tables under every measurement definition and run count, side by side (edqd.analysis._definitions).
rule definitions:
    input:
        metrics=[f"results/{v.prefix}metrics/runs.csv" for v in VIEWS],
        paper_z=[f"results/{v.prefix}tables/paper_z.csv" for v in VIEWS],
    output:
        report(
            f"results/tables/{DEFINITIONS_PAGE}",
            caption="../report/definitions.rst",
            category="Paper comparison",
            labels={"table": "Tables 2-5: each definition, N = 30 and 31"},
        ),
    log:
        "logs/definitions.log",
    benchmark:
        "benchmarks/workflow/definitions.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        labels=[v.label for v in VIEWS],
        config=tables_settings,
        code=source_hash("definitions"),
    message:
        "definitions: the paper's tables under each definition -> results/tables/definitions.html"
    shell:
        "edqd definitions --labels {params.labels:q} --metrics {input.metrics} --paper-z {input.paper_z}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"


rule config_report:
    output:
        html=report(
            "results/config.html",
            caption="../report/config.rst",
            category="Configuration",
            labels={"file": "config"},
        ),
        yaml="results/config.yaml",
    log:
        "logs/config_report.log",
    benchmark:
        "benchmarks/workflow/config_report.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=full_config_settings,
        code=source_hash("config-report"),
    message:
        "config_report: the resolved config -> results/config.yaml"
    shell:
        "edqd config-report --config-json @{params.config:q} --out {output} > {log} 2>&1"


# One lifetime of the drawn run at the final generation (edqd animate), replayed from its final_state.npz. The
# report shows PNG, JPEG and SVG images but no GIF, so the GIF also comes inside an SVG (edqd.viz.pages.gif_svg).
rule animate:
    input:
        state=lambda wildcards: f"results/runs/{wildcards.treatment}/{config['analysis']['drawn_seed']}/final_state.npz",
    output:
        gif="results/animations/{treatment}.gif",
        svg=report(
            "results/animations/{treatment}.svg",
            caption="../report/animation.rst",
            category="Animations",
            labels={"treatment": "{treatment}"},
        ),
    log:
        "logs/animate/{treatment}.log",
    benchmark:
        "benchmarks/workflow/animate/{treatment}.tsv"
    conda:
        ENV
    threads: 1
    params:
        run_config=main_run_settings,
        seed=lookup(dpath="analysis/drawn_seed", within=config),
        every=lookup(dpath="animation/every", within=config),
        fps=lookup(dpath="animation/fps", within=config),
        dpi=lookup(dpath="animation/dpi", within=config),
        code=source_hash("animate"),
    message:
        "animate: one lifetime of {wildcards.treatment} -> {output.gif}"
    shell:
        "edqd animate --treatment {wildcards.treatment} --seed {params.seed} --state {input.state:q}"
        " --every {params.every} --fps {params.fps} --dpi {params.dpi} --config-json @{params.run_config:q}"
        " --out {output.gif:q} --svg {output.svg:q} > {log} 2>&1"
