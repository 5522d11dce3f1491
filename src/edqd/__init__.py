"""edqd: a reproduction of EDQD (Hart, Steyven, Paechter, GECCO 2018).

Subpackages:
    sim       the Numba swarm simulator (arena, sensors, motion, tokens, radio contacts)
    evo       the map archive (LocalMaps, insert, merge, select), the treatments and variation
    analysis  n_occ, precision, swarm-map, optimum, the statistical test chain, tables and figures
"""

__version__ = "0.1.0"
