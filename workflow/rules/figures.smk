# The paper's figures, PNG and PDF (edqd.analysis._figures; one colour per treatment).
rule figures:
    input:
        metrics="results/metrics/runs.csv",
        history="results/metrics/n_occ_history.csv",
        maps="results/metrics/maps.npz",
    output:
        n_occ_violin=report(
            "results/figures/n_occ_violin.png",
            caption="../report/n_occ_violin.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "n_occ violin", "paper": "Fig. 3"},
        ),
        expressed_map_occupancy=report(
            "results/figures/expressed_map_occupancy.png",
            caption="../report/expressed_map_occupancy.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "expressed map, occupancy", "paper": "Fig. 4"},
        ),
        n_occ_generations=report(
            "results/figures/n_occ_generations.png",
            caption="../report/n_occ_generations.rst",
            category="Figures",
            subcategory="Diversity",
            labels={"figure": "n_occ over generations", "paper": "Fig. 5"},
        ),
        expressed_map_fitness=report(
            "results/figures/expressed_map_fitness.png",
            caption="../report/expressed_map_fitness.rst",
            category="Figures",
            subcategory="Quality",
            labels={"figure": "expressed map, fitness", "paper": "Fig. 6"},
        ),
        precision_localmap_violin=report(
            "results/figures/precision_localmap_violin.png",
            caption="../report/precision_localmap_violin.rst",
            category="Figures",
            subcategory="Quality",
            labels={"figure": "LocalMap precision", "paper": "Fig. 7"},
        ),
        swarm_map_fitness=report(
            "results/figures/swarm_map_fitness.png",
            caption="../report/swarm_map_fitness.rst",
            category="Figures",
            subcategory="Swarm-map",
            labels={"figure": "swarm-map, fitness", "paper": "Fig. 8"},
        ),
        precision_swarm_map_violin=report(
            "results/figures/precision_swarm_map_violin.png",
            caption="../report/precision_swarm_map_violin.rst",
            category="Figures",
            subcategory="Swarm-map",
            labels={"figure": "swarm-map precision", "paper": "Fig. 9"},
        ),
        pdf=expand("results/figures/{figure}.pdf", figure=FIGURES),
    log:
        "logs/figures.log",
    benchmark:
        "benchmarks/workflow/figures.tsv"
    conda:
        ENV
    threads: 1
    params:
        config=figures_config_json,
        code=source_hash("figures"),
    shell:
        "edqd figures --metrics {input.metrics} --history {input.history} --maps {input.maps}"
        " --config-json {params.config:q} --out {output} > {log} 2>&1"
