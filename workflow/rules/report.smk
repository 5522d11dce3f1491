# What the HTML report shows besides the figures and tables: the paper beside ours, and the config used.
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
        other=expand("results/tables/{table}.{ext}", table=COMPARISON_TABLES, ext=["csv", "tex"]),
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
    message:
        "paper_comparison: the paper's tables beside ours -> results/tables/paper_comparison.html, paper_z.html"
    shell:
        "edqd tables --metrics {input.metrics} --stats {input.stats}"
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


# One lifetime of the drawn run at the final generation (edqd animate), replayed from its final_state.pkl. The
# report shows PNG, JPEG and SVG images but no GIF, so the GIF also comes inside an SVG (edqd.viz.pages.gif_svg).
rule animate:
    input:
        state=lambda wildcards: f"results/runs/{wildcards.treatment}/{config['analysis']['drawn_seed']}/final_state.pkl",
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
