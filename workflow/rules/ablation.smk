# The fidelity ablation (docs/fidelity.md §3): the paper's conclusions under the authors' reading of the quirks
# and under the paper's, from the stats of results/ablation/{authors,paper}/ (simulate -> optimum -> metrics ->
# stats with arm = ablation/{reading}/, common.smk).
rule ablation_compare:
    input:
        authors=ablation_inputs("authors"),
        paper=ablation_inputs("paper"),
    output:
        html=report(
            "results/ablation/comparison.html",
            caption="../report/ablation_comparison.rst",
            category="Fidelity ablation",
            labels={"table": "Tables 2-5: authors' code vs paper's text"},
        ),
        other=expand("results/ablation/comparison.{ext}", ext=["csv", "tex"]),
    log:
        "logs/ablation/comparison.log",
    benchmark:
        "benchmarks/workflow/ablation/comparison.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=ablation_settings,
        code=source_hash("ablation-compare"),
    message:
        "ablation_compare: the paper's conclusions under both readings -> results/ablation/"
    shell:
        "edqd ablation-compare --authors {input.authors} --paper {input.paper}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"
