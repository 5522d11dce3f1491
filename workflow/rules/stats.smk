# The paper's test chain for every pair of treatments (paper §4; {arm} as in simulate.smk, {view} as in
# metrics.smk), then the paper's tables: today's view's with the report's captions, every other view's alike.
rule stats:
    input:
        metrics="results/{arm}{view}metrics/runs.csv",
    output:
        expand("results/{{arm}}{{view}}stats/{name}.csv", name=STATS),
    log:
        "logs/{arm}{view}stats.log",
    benchmark:
        "benchmarks/workflow/{arm}{view}stats.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=stats_settings,
        code=source_hash("stats"),
    message:
        "stats: {wildcards.arm}{wildcards.view}the paper's test chain for every pair of treatments"
    shell:
        "edqd stats --metrics {input.metrics} --config-json @{params.config:q}"
        " --out {output} > {log} 2>&1"


rule tables:
    input:
        metrics="results/metrics/runs.csv",
        stats=expand("results/stats/{name}.csv", name=STATS),
    output:
        uniqB=report(
            "results/tables/uniqB.html",
            caption="../report/uniqB.rst",
            category="Tables",
            subcategory="Diversity",
            labels={"table": "Table 2: uniqB"},
        ),
        numBehaviours=report(
            "results/tables/numBehaviours.html",
            caption="../report/numBehaviours.rst",
            category="Tables",
            subcategory="Diversity",
            labels={"table": "Table 3: numBehaviours"},
        ),
        precisionLM=report(
            "results/tables/precisionLM.html",
            caption="../report/precisionLM.rst",
            category="Tables",
            subcategory="Quality",
            labels={"table": "Table 4: precisionLM"},
        ),
        swarmP=report(
            "results/tables/swarmP.html",
            caption="../report/swarmP.rst",
            category="Tables",
            subcategory="Swarm-map",
            labels={"table": "Table 5: swarmP"},
        ),
        details=report(
            "results/tables/pairwise_tests.html",
            caption="../report/pairwise_tests.rst",
            category="Tables",
            subcategory="All tests",
            labels={"table": "pairwise tests"},
        ),
        other=expand("results/tables/{table}.{ext}", table=TABLES, ext=["csv", "tex"]),
    log:
        "logs/tables.log",
    benchmark:
        "benchmarks/workflow/tables.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=tables_settings,
        code=source_hash("tables"),
    message:
        "tables: the paper's Tables 2-5 -> results/tables/"
    shell:
        "edqd tables --metrics {input.metrics} --stats {input.stats}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"


rule view_tables:
    input:
        metrics="results/{view}metrics/runs.csv",
        stats=expand("results/{{view}}stats/{name}.csv", name=STATS),
    output:
        expand(
            "results/{{view}}tables/{table}.{ext}",
            table=[*TABLES, *COMPARISON_TABLES],
            ext=["csv", "tex", "html"],
        ),
        "results/{view}tables/pairwise_tests.html",
    log:
        "logs/{view}tables.log",
    benchmark:
        "benchmarks/workflow/{view}tables.tsv"
    wildcard_constraints:
        view="n[0-9]+/(authors/)?|authors/",
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=tables_settings,
        code=source_hash("tables"),
    message:
        "view_tables: the paper's Tables 2-5 and paper_z under {wildcards.view} -> results/{wildcards.view}tables/"
    shell:
        "edqd tables --metrics {input.metrics} --stats {input.stats}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"
