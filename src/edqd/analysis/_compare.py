"""The paper's p-values and ours on one scale: z, their difference, the test floors, and A12 with an interval.

"Agree" (``paper_comparison``) compares two p-values at a threshold; this module asks how far apart they are.
A two-sided p becomes z = Phi^-1(1 - p/2), signed by the direction ("<" negative); if both studies measure the
same effect with the same number of runs, z_ours - z_paper is roughly normal with variance 2, so
(z_ours - z_paper)/sqrt(2) is roughly standard normal, and its two-sided p says whether the two studies differ
by more than chance. Where a p sits at its test's floor (below, :func:`kw_floor`) its z is a lower bound only,
and the difference is flagged.

    PAPER_RUNS          31: the runs per treatment the paper's floors reveal (not the 30 it states)
    kw_floor            the smallest Kruskal-Wallis p of n_a vs n_b values, untied or with given ties
    kw_floor_of         the floor given the tie structure of two observed samples
    z_of_p              a two-sided p as a signed z
    a12_interval        Vargha-Delaney A12 with a BCa bootstrap interval, from a named stream
    a12_difference_interval   one pair's A12 in two studies minus each other, with a BCa interval
    bootstrap_stream    the named, seeded random stream of one pair's bootstrap
    z_comparison        the table: per paper table and pair, both p, both z, the difference, floors, A12
                        (its interval NaN where a treatment has one run)
    Z_COLUMNS           its columns
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

from edqd.analysis._aggregate import PAIRWISE, comparison_treatments, drop_missing
from edqd.analysis._paper import PAIRWISE_TABLES

PAPER_RUNS = 31
"""Runs per treatment that the paper's p-values reveal (it states 30): its repeated 1.34e-11 is the untied
Kruskal-Wallis floor of 31 vs 31 (1.335e-11; 30 vs 30 gives 2.87e-11), and its five Table 3 medians are
integers, which an odd count forces (docs/metrics.md, "Reading the paper's tables")."""

FLOOR_RTOL = 5e-3
"""A p within this relative distance above a floor counts as at the floor: the paper prints 3 digits."""

BOOTSTRAP_SEED = 20180715
"""Entropy of the A12 bootstrap's streams (a fixed number: the interval is part of a table whose bytes are
pinned; GECCO 2018 began on 15 July 2018)."""

BOOTSTRAP_KEY = 0xB007
"""First spawn key of the bootstrap's streams: apart from the run purposes of ``edqd._rng.PURPOSES`` (0-5)."""

N_RESAMPLES = 9999
"""Bootstrap resamples of each A12 interval."""

LEVEL = 0.95
"""Confidence level of the A12 interval."""


# --------------------------------------------------------------------------------------------------------
# floors and z
# --------------------------------------------------------------------------------------------------------


def _tie_groups(name: str, n: int, ties: Sequence[int] | None) -> list[int]:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"{name}: the sample size must be an integer >= 1, got {n!r}")
    if ties is None:
        return [1] * int(n)
    groups = [int(t) for t in ties]
    if any(t < 1 for t in groups) or sum(groups) != n:
        raise ValueError(f"{name}: tie groups must be sizes >= 1 that add up to n = {n}, got {list(ties)}")
    return groups


def kw_floor(n_a: int, n_b: int, ties_a: Sequence[int] | None = None, ties_b: Sequence[int] | None = None) -> float:
    """The smallest two-sample Kruskal-Wallis p (tie-corrected, as R and scipy): every a below every b.

    Complete separation gives the largest H a rank test can reach for these sizes, so no p of that test goes
    below it (with ties, no p of samples with these tie groups). Ties inside a sample shrink the tie
    correction's denominator, raise H and lower the floor; the order of the groups does not matter, since the
    rank sums of separated samples are fixed.

    Args:
        n_a: size of the lower sample.
        n_b: size of the upper sample.
        ties_a: sizes of the groups of equal values inside the lower sample (they add up to n_a); None: untied.
        ties_b: the same for the upper sample.

    Returns:
        The p-value of ``scipy.stats.kruskal`` on such samples; 1.0 for n_a = n_b = 1 with no ties between.

    Raises:
        ValueError: a size is not an integer >= 1, or tie groups do not add up to their sample size.
    """
    ga, gb = _tie_groups("n_a", n_a, ties_a), _tie_groups("n_b", n_b, ties_b)
    a = np.repeat(np.arange(len(ga), dtype=np.float64), ga)
    b = np.repeat(np.arange(len(ga), len(ga) + len(gb), dtype=np.float64), gb)
    return float(stats.kruskal(a, b).pvalue)


def kw_floor_of(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> float:
    """:func:`kw_floor` for the sizes and the ties inside two observed samples: how low their test could go."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return kw_floor(x.size, y.size, np.unique(x, return_counts=True)[1], np.unique(y, return_counts=True)[1])


def z_of_p(p: float, sign: float = 1.0) -> float:
    """A two-sided p as z = Phi^-1(1 - p/2), with the sign of ``sign`` (0 gives 0).

    ``norm.isf(p / 2)`` keeps the precision where 1 - p/2 would round to 1 (our p go down to 1e-63).

    Raises:
        ValueError: ``p`` is not in (0, 1].
    """
    if not 0 < p <= 1:
        raise ValueError(f"p must be in (0, 1], got {p!r}")
    z = float(np.sign(sign)) * float(stats.norm.isf(p / 2))
    return z if z != 0 else 0.0  # no "-0" in a table


def _direction_sign(direction: str) -> float:
    return {"<": -1.0, ">": 1.0}.get(direction, 0.0)


# --------------------------------------------------------------------------------------------------------
# A12 and its interval
# --------------------------------------------------------------------------------------------------------


def bootstrap_stream(comparison: str, a: str, b: str) -> np.random.Generator:
    """The generator of one pair's bootstrap: ``SeedSequence(BOOTSTRAP_SEED)`` with a spawn key of its own.

    As ``edqd._rng.stream`` names a run's streams by purpose, this names each pair's stream by what it is for
    (key :data:`BOOTSTRAP_KEY`) and by the comparison and treatments (a hash of the names, not a position), so
    that adding a pair or a table never reshuffles another's resamples.
    """
    digest = hashlib.sha256(f"{comparison}\0{a}\0{b}".encode()).digest()
    key = tuple(int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4))
    ss = np.random.SeedSequence(BOOTSTRAP_SEED, spawn_key=(BOOTSTRAP_KEY, *key))
    return np.random.Generator(np.random.PCG64(ss))


def _a12_batch(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    """A12 of every pair of resamples along ``axis``: P(x > y) + P(x = y)/2 (exact, by counting)."""
    x, y = np.moveaxis(x, axis, -1), np.moveaxis(y, axis, -1)
    gt = (x[..., :, None] > y[..., None, :]).sum(axis=(-2, -1))
    eq = (x[..., :, None] == y[..., None, :]).sum(axis=(-2, -1))
    return (gt + 0.5 * eq) / (x.shape[-1] * y.shape[-1])


def a12_interval(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, rng: np.random.Generator,
    n_resamples: int = N_RESAMPLES, level: float = LEVEL,
) -> tuple[float, float, float]:
    """Vargha-Delaney A12 of ``a`` against ``b`` and its bias-corrected and accelerated (BCa) bootstrap interval.

    Each sample is resampled on its own (the treatments' runs are independent), ``scipy.stats.bootstrap``
    with ``method="BCa"``. BCa, not the percentile interval: A12 is bounded in [0, 1] and its sampling
    distribution is skewed as it nears a bound, where the percentile interval is off-centre; BCa corrects
    the bias and the skew (Efron 1987) and stays inside the bootstrap distribution's range. Where every
    resample gives the same A12 (complete separation, A12 = 0 or 1), BCa is undefined and the interval is
    that point: the bootstrap cannot show uncertainty there (the table says so).

    Args:
        a: 1-D sample, n >= 2.
        b: the other 1-D sample, n >= 2.
        rng: the stream to draw from (:func:`bootstrap_stream`); never an unseeded one.
        n_resamples: bootstrap resamples.
        level: confidence level.

    Returns:
        ``(a12, low, high)``.

    Raises:
        ValueError: a sample has fewer than 2 values.
    """
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.size < 2 or y.size < 2:
        raise ValueError(f"a12_interval: samples need n >= 2 each, got {x.size} and {y.size}")
    point = float(_a12_batch(x, y))
    if np.min(x) > np.max(y) or np.max(x) < np.min(y) or (np.all(x == x[0]) and np.all(y == y[0])):
        return point, point, point  # every resample is separated (or constant) alike: one value
    res = stats.bootstrap((x, y), _a12_batch, n_resamples=n_resamples, confidence_level=level, method="BCa",
                          vectorized=True, paired=False, rng=rng, batch=1000)
    ci = res.confidence_interval
    return point, float(ci.low), float(ci.high)


def a12_difference_interval(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, c: Sequence[float] | np.ndarray,
    d: Sequence[float] | np.ndarray, rng: np.random.Generator, n_resamples: int = N_RESAMPLES, level: float = LEVEL,
) -> tuple[float, float, float]:
    """A12(a, b) - A12(c, d) and its BCa bootstrap interval: one pair's effect in two studies, compared.

    The four samples are resampled each on its own (four independent sets of runs). Where both pairs are
    completely separated every resample gives the same difference: the interval is that point, as in
    :func:`a12_interval`; where BCa is undefined otherwise, the bounds are NaN.

    Raises:
        ValueError: a sample has fewer than 2 values.
    """
    xs = [np.asarray(s, dtype=np.float64) for s in (a, b, c, d)]
    if min(x.size for x in xs) < 2:
        raise ValueError(f"a12_difference_interval: samples need n >= 2 each, got {[x.size for x in xs]}")
    point = float(_a12_batch(xs[0], xs[1]) - _a12_batch(xs[2], xs[3]))

    def separated(x: np.ndarray, y: np.ndarray) -> bool:
        return bool(np.min(x) > np.max(y) or np.max(x) < np.min(y))

    if separated(xs[0], xs[1]) and separated(xs[2], xs[3]):
        return point, point, point

    def difference(w, x, y, z, axis=-1):
        return _a12_batch(w, x, axis) - _a12_batch(y, z, axis)

    with np.errstate(invalid="ignore", divide="ignore"):
        res = stats.bootstrap(tuple(xs), difference, n_resamples=n_resamples, confidence_level=level,
                              method="BCa", vectorized=True, paired=False, rng=rng, batch=1000)
    return point, float(res.confidence_interval.low), float(res.confidence_interval.high)


# --------------------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------------------

Z_COLUMNS: tuple[str, ...] = (
    "table", "comparison", "treatment_a", "treatment_b",
    "paper_direction", "paper_p", "paper_z", "paper_sign", "paper_floor", "paper_at_floor",
    "our_direction", "our_test", "our_p", "our_z", "our_floor", "our_at_floor",
    "dz_sqrt2", "p_dz", "a12", "a12_low", "a12_high", "n_a", "n_b",
)
"""Columns of :func:`z_comparison` (docs/metrics.md, "The paper on one scale")."""


def _our_sign(c: dict) -> float:
    """The side of our effect, also where it is not significant: A12's after Kruskal-Wallis, else the means'."""
    if c["direction"] in ("<", ">"):
        return _direction_sign(c["direction"])
    if c["test"] == "kruskal":
        return float(np.sign(float(c["a12"]) - 0.5))
    return float(np.sign(float(c["mean_a"]) - float(c["mean_b"])))


def z_comparison(metrics: pd.DataFrame, stats_by_name: dict[str, pd.DataFrame],
                 treatments: Sequence[str]) -> pd.DataFrame:
    """Every pair of the paper's Tables 2, 4 and 5 on the z scale, ours beside the paper's, in the paper's order.

    Per pair: the paper's direction, p, signed z (a "=" pair has no published side: it takes ours,
    ``paper_sign = "ours"``, which makes the difference the smallest it can be; positive where ours has none
    either, A12 = 1/2 or equal means, where either side gives the same difference), the Kruskal-Wallis floor of
    :data:`PAPER_RUNS` vs :data:`PAPER_RUNS` untied (ties only lower it; the paper's ties are unknown) and
    whether its p is at or below it; ours likewise (our floor from our samples' own ties, after Kruskal-Wallis
    only: Welch and ANOVA have no floor); (z_ours - z_paper)/sqrt(2), NaN where either p is at its floor (a
    z there is only a lower bound), and its two-sided p; A12 with its BCa 95% interval (:func:`a12_interval`).

    Args:
        metrics: per-run metrics (``edqd metrics``): the values A12 is resampled from.
        stats_by_name: comparison name (n_occ, localmap_precision, swarm_map_precision) -> its pairwise stats
            (``edqd stats``, or read back from their CSV).
        treatments: the configured treatments, in order.

    Returns:
        One row per pair that both studies have, in :data:`Z_COLUMNS`.
    """
    paper_floor = kw_floor(PAPER_RUNS, PAPER_RUNS)
    rows = []
    for name, (label, cells) in PAIRWISE_TABLES.items():
        ours = stats_by_name.get(name)
        if ours is None or ours.empty:
            continue
        our_cells = {(r["treatment_a"], r["treatment_b"]): r for r in ours.to_dict("records")}
        values = drop_missing(metrics, PAIRWISE[name][0], comparison_treatments(name, treatments))
        groups = {str(t): g.to_numpy(dtype=np.float64) for t, g in values.groupby("treatment")["value"]}
        for (a, b), pp in cells.items():
            c = our_cells.get((a, b))
            if c is None or a not in groups or b not in groups:
                continue
            x, y = groups[a], groups[b]
            sign = _our_sign(c)
            paper_sign = _direction_sign(pp.direction) or sign or 1.0  # "=" and no effect of ours: |z|
            z_paper = z_of_p(pp.p, paper_sign)
            p_ours = float(c["p"])
            z_ours = z_of_p(p_ours, sign)
            our_floor = kw_floor_of(x, y) if c["test"] == "kruskal" else math.nan
            paper_at = pp.p <= paper_floor * (1 + FLOOR_RTOL)
            ours_at = bool(p_ours <= our_floor * (1 + 1e-9)) if not math.isnan(our_floor) else False
            d = (z_ours - z_paper) / math.sqrt(2) if not (paper_at or ours_at) else math.nan
            if x.size >= 2 and y.size >= 2:
                a12, lo, hi = a12_interval(x, y, bootstrap_stream(name, a, b))
            else:  # one run: nothing to resample
                a12, lo, hi = float(c["a12"]), math.nan, math.nan
            rows.append({
                "table": label, "comparison": name, "treatment_a": a, "treatment_b": b,
                "paper_direction": pp.direction, "paper_p": pp.p, "paper_z": z_paper,
                "paper_sign": "given" if pp.direction in ("<", ">") else "ours",
                "paper_floor": paper_floor, "paper_at_floor": bool(paper_at),
                "our_direction": c["direction"], "our_test": c["test"], "our_p": p_ours, "our_z": z_ours,
                "our_floor": our_floor, "our_at_floor": ours_at,
                "dz_sqrt2": d, "p_dz": 2 * float(stats.norm.sf(abs(d))) if not math.isnan(d) else math.nan,
                "a12": a12, "a12_low": lo, "a12_high": hi, "n_a": int(x.size), "n_b": int(y.size),
            })
    return pd.DataFrame(rows, columns=list(Z_COLUMNS))
