# The paper's figures, PNG and PDF (edqd.analysis._figures; one colour per treatment).
# One label per item: the report turns a second label with exactly two values in a subcategory into a toggle,
# and its menu page then fails to render (Snakemake 9.27); the paper's number leads the label instead.
rule figures:
    input:
        metrics="results/metrics/runs.csv",
        history="results/metrics/n_occ_history.csv",
        maps="results/metrics/maps.npz",
        runs=expand(
            "results/runs/{treatment}/{seed}/run.npz",
            treatment=TREATMENTS,
            seed=range(BASE_SEEDS),  # the runs of results/metrics/ (today's view)
        ),
    output:
        n_occ_violin=report(
            "results/figures/n_occ_violin.png",
            caption="../report/n_occ_violin.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "Fig. 3: n_occ violin"},
        ),
        expressed_map_occupancy=report(
            "results/figures/expressed_map_occupancy.png",
            caption="../report/expressed_map_occupancy.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "Fig. 4: expressed map, occupancy"},
        ),
        n_occ_generations=report(
            "results/figures/n_occ_generations.png",
            caption="../report/n_occ_generations.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "Fig. 5: n_occ over generations"},
        ),
        expressed_map_fitness=report(
            "results/figures/expressed_map_fitness.png",
            caption="../report/expressed_map_fitness.rst",
            category="Figures",
            subcategory="Quality",
            labels={"figure": "Fig. 6: expressed map, fitness"},
        ),
        precision_localmap_violin=report(
            "results/figures/precision_localmap_violin.png",
            caption="../report/precision_localmap_violin.rst",
            category="Figures",
            subcategory="Quality",
            labels={"figure": "Fig. 7: LocalMap precision"},
        ),
        swarm_map_fitness=report(
            "results/figures/swarm_map_fitness.png",
            caption="../report/swarm_map_fitness.rst",
            category="Figures",
            subcategory="Swarm-map",
            labels={"figure": "Fig. 8: swarm-map, fitness"},
        ),
        precision_swarm_map_violin=report(
            "results/figures/precision_swarm_map_violin.png",
            caption="../report/precision_swarm_map_violin.rst",
            category="Figures",
            subcategory="Swarm-map",
            labels={"figure": "Fig. 9: swarm-map precision"},
        ),
        pdf=expand("results/figures/{figure}.pdf", figure=FIGURES),
    log:
        "logs/figures.log",
    benchmark:
        "benchmarks/workflow/figures.tsv"
    priority: PRIORITY["paper"]
    conda:
        ENV
    threads: 1
    params:
        config=figures_settings,
        code=source_hash("figures"),
    message:
        "figures: the paper's Figs. 3-9 -> results/figures/"
    shell:
        "edqd figures --metrics {input.metrics} --history {input.history} --maps {input.maps} --runs {input.runs}"
        " --config-json @{params.config:q} --out {output} > {log} 2>&1"
