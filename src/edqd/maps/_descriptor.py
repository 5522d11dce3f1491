"""The behaviour descriptor and its binning: what a lifetime did -> (p0, p1) -> the cell (authors-code §10).

Feature 0 is the token ratio, feature 1 the normalised maximum distance, each scaled by ``bin_scale`` (the
authors' 14.5 or the paper's 15, quirk Q19) and kept in double, as the authors store them: the cell of an
entry is always :func:`cell_of` of that double position.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "BIN_SCALE_AUTHORS",
    "N_BINS",
    "cell_of",
    "cells_of",
    "descriptor_position",
    "descriptor_positions",
    "token_ratio",
]

N_BINS = 15
"""Intervals per feature dimension, ``gEDQDNbOfIntervals`` (authors-code §1): 15 x 15 = 225 cells."""

BIN_SCALE_AUTHORS = N_BINS - 0.5
"""The authors' feature scale N - 0.5 = 14.5 (authors-code §10, quirk Q19). The paper's reading is N = 15."""


@njit(cache=True)
def token_ratio(n0: int, n1: int, ratio_when_no_tokens: float = 0.5) -> float:
    """Feature 0: fraction of group-0 tokens, n0 / (n0 + n1) (authors-code §10.1, quirks Q20, Q21).

    The authors' code tests n1 first, so n0 = 0 < n1 gives 0, and n0 > 0 = n1 gives 1. No token at
    all gives ``ratio_when_no_tokens`` (0.5, i.e. bin 7 under either scale).
    """
    if n1 > 0:
        return n0 / (n0 + n1)
    if n0 > 0:
        return 1.0
    return ratio_when_no_tokens


@njit(cache=True)
def _descriptor_position(n0, n1, max_dist, norm, bin_scale, n_bins, ratio_when_no_tokens):
    p0 = bin_scale * token_ratio(n0, n1, ratio_when_no_tokens)
    p1 = 0.0
    if max_dist > 0:
        p1 = max_dist / norm * bin_scale
        if p1 < 0.0:
            p1 = 0.0
        if bin_scale < n_bins:
            # authors (authors-code §10.2): anything above the last bin's lower edge goes to 14.5
            if p1 > n_bins - 1:
                p1 = bin_scale
        elif p1 > bin_scale:
            # paper scale (Q19): d/D > 1 is clamped to 1, the top edge of the last bin
            p1 = bin_scale
    return p0, p1


def _check_descriptor_args(bin_scale: float, n_bins: int, ratio_when_no_tokens: float) -> None:
    if bin_scale not in (n_bins - 0.5, float(n_bins)):
        raise ValueError(
            f"bin_scale must be n_bins - 0.5 = {n_bins - 0.5} (authors) or n_bins = {float(n_bins)} "
            f"(paper), got {bin_scale}"
        )
    if not 0.0 <= ratio_when_no_tokens <= 1.0:
        raise ValueError(f"ratio_when_no_tokens must be in [0, 1], got {ratio_when_no_tokens}")


def descriptor_position(
    n0: int,
    n1: int,
    max_dist: float,
    norm: float,
    bin_scale: float = BIN_SCALE_AUTHORS,
    n_bins: int = N_BINS,
    ratio_when_no_tokens: float = 0.5,
) -> tuple[float, float]:
    """Scaled behaviour features (p0, p1) of one lifetime, as stored in a map entry (authors-code §10).

    p0 = bin_scale x token ratio. For the distance, the authors' code (``bin_scale`` = 14.5) does:
    d > 0: p1 = d / D x 14.5, p1 < 0 -> 0, p1 > 14 -> 14.5; d = 0: p1 = 0. So bin 14 of both
    features is half width, and every p1 in (14, 14.5] is moved to 14.5, which matters only to the
    tie-break (Q19). The paper's reading (``bin_scale`` = 15, 15 equal bins) instead clamps d/D to 1,
    i.e. p1 to at most 15, and keeps the coordinate otherwise; :func:`cell_of` puts 15 into bin 14.

    Args:
        n0: tokens of group 0 collected in the lifetime.
        n1: tokens of group 1 collected in the lifetime.
        max_dist: maximum (integer) distance from the start point (authors-code §10.2, Q32).
        norm: the normaliser D = |P - c| + radius (> 0; Q1, Q2).
        bin_scale: 14.5 (authors, default) or 15 (paper), quirk Q19.
        n_bins: bins per dimension.
        ratio_when_no_tokens: feature 0 when n0 = n1 = 0 (Q20).

    Returns:
        (p0, p1), each in [0, bin_scale], as float64.

    Raises:
        ValueError: ``bin_scale`` is neither n_bins - 0.5 nor n_bins, ``ratio_when_no_tokens`` is
            outside [0, 1], or ``norm`` <= 0.
    """
    _check_descriptor_args(bin_scale, n_bins, ratio_when_no_tokens)
    if not norm > 0:
        raise ValueError(f"norm must be > 0, got {norm}")
    p0, p1 = _descriptor_position(
        int(n0), int(n1), float(max_dist), float(norm), float(bin_scale), int(n_bins),
        float(ratio_when_no_tokens),
    )
    return float(p0), float(p1)


@njit(cache=True)
def _descriptor_positions(n0, n1, max_dist, norm, bin_scale, n_bins, ratio_when_no_tokens, out):
    for r in range(n0.shape[0]):
        p0, p1 = _descriptor_position(n0[r], n1[r], max_dist[r], norm[r], bin_scale, n_bins,
                                      ratio_when_no_tokens)
        out[r, 0] = p0
        out[r, 1] = p1


def descriptor_positions(
    n0: np.ndarray,
    n1: np.ndarray,
    max_dist: np.ndarray,
    norm: np.ndarray,
    bin_scale: float = BIN_SCALE_AUTHORS,
    n_bins: int = N_BINS,
    ratio_when_no_tokens: float = 0.5,
) -> np.ndarray:
    """Batched :func:`descriptor_position` for all robots: (R,) arrays -> (R, 2) float64.

    Raises:
        ValueError: the inputs are not four 1-D arrays of one length, any ``norm`` <= 0, or as
            :func:`descriptor_position`.
    """
    _check_descriptor_args(bin_scale, n_bins, ratio_when_no_tokens)
    args = [np.asarray(a) for a in (n0, n1, max_dist, norm)]
    n = args[0].shape
    for name, a in zip(("n0", "n1", "max_dist", "norm"), args, strict=True):
        if a.ndim != 1 or a.shape != n:
            raise ValueError(f"{name} must have shape (n_robots,) = {n}, got {a.shape}")
    if not np.all(args[3] > 0):
        raise ValueError(f"norm must be > 0 everywhere, got min {args[3].min()}")
    out = np.empty((n[0], 2), dtype=np.float64)
    _descriptor_positions(
        args[0].astype(np.int64), args[1].astype(np.int64), args[2].astype(np.float64),
        args[3].astype(np.float64), float(bin_scale), int(n_bins), float(ratio_when_no_tokens), out,
    )
    return out


@njit(cache=True)
def cell_of(p0: float, p1: float, n_bins: int = N_BINS) -> tuple[int, int]:
    """Cell (i, j) = (floor(p0), floor(p1)), each clamped to [0, n_bins - 1] (authors-code §10.3, Q19).

    The clamp matters only under the paper's 15-scale, where p = 15 (ratio 1, or d/D >= 1) goes
    to bin 14; under the authors' 14.5-scale floor already gives at most 14.
    """
    i = min(max(math.floor(p0), 0), n_bins - 1)
    j = min(max(math.floor(p1), 0), n_bins - 1)
    return i, j


@njit(cache=True)
def _cells_of(position, n_bins, out):
    for r in range(position.shape[0]):
        # the cell of the double position, as insert_entry computes it (authors-code §10.3)
        out[r, 0], out[r, 1] = cell_of(position[r, 0], position[r, 1], n_bins)


def cells_of(position: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Batched :func:`cell_of` of (R, 2) float64 positions, as the insert bins them: (R, 2) int64."""
    position = np.asarray(position, dtype=np.float64)
    if position.ndim != 2 or position.shape[1] != 2:
        raise ValueError(f"position must have shape (n_robots, 2), got {position.shape}")
    out = np.empty(position.shape, dtype=np.int64)
    _cells_of(position, int(n_bins), out)
    return out
