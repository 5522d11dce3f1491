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
            labels={"table": "paper vs ours", "paper": "Tables 2-5"},
        ),
        other=expand("results/tables/paper_comparison.{ext}", ext=["csv", "tex"]),
    log:
        "logs/paper_comparison.log",
    benchmark:
        "benchmarks/workflow/paper_comparison.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=tables_config_json,
        code=source_hash("tables"),
    shell:
        "edqd tables --metrics {input.metrics} --stats {input.stats}"
        " --config-json {params.config:q} --out {output} > {log} 2>&1"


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
    conda:
        ENV
    threads: 1
    params:
        config=full_config_json,
        code=source_hash("report"),
    shell:
        "edqd config-report --config-json {params.config:q} --out {output} > {log} 2>&1"
