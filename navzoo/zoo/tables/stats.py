"""Interval estimates the tables share: Wilson intervals of pooled episodes, rliable's bootstrap."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["wilson", "pooled_rate", "iqm", "bootstrap_interval", "fmt_interval", "fmt_difference"]


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion (``nan`` for ``n = 0``)."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def pooled_rate(outcomes: list[bool]) -> tuple[float, float, float] | None:
    """(rate, Wilson low, high) of the pooled episodes, or None when there are none."""
    if not outcomes:
        return None
    return (float(np.mean(outcomes)), *wilson(int(sum(outcomes)), len(outcomes)))


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean of a (runs, tasks) score matrix: the number ``rliable.metrics.aggregate_iqm`` gives.

    The same computation as scipy's ``trim_mean(scores, 0.25, axis=None)`` (which rliable
    calls), partition and slice included, so the result is bit for bit the same (a test
    checks it), without scipy's argument-checking wrapper: that wrapper was ~85 % of a
    leaderboard rebuild (the bootstrap evaluates the IQM 2,000 times per interval)."""
    a = np.ravel(np.asarray(scores, dtype=float))
    if a.size == 0 or np.isnan(a).any():
        return math.nan
    low = int(0.25 * a.size)
    kept = np.partition(a, (low, a.size - low - 1))[low:a.size - low]
    return np.float64(np.add.reduce(kept) / kept.size)  # what np.mean computes, without its dispatch


def bootstrap_interval(scores: np.ndarray, aggregate, reps: int, seed: int) -> tuple[float, float, float]:
    """(point, low, high) of ``aggregate`` over a (runs, tasks) score matrix: rliable's stratified bootstrap."""
    from rliable import library as rly

    # rliable's StratifiedBootstrap draws from numpy's global generator (its random_state
    # argument only reaches arch), so seed that, and restore it afterwards
    state = np.random.get_state()  # noqa: NPY002 (the legacy global generator is what rliable uses)
    np.random.seed(seed)  # noqa: NPY002
    try:
        point, ci = rly.get_interval_estimates({"x": scores}, lambda x: np.array([aggregate(x)]), reps=reps)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    return float(point["x"][0]), float(ci["x"][0, 0]), float(ci["x"][1, 0])


def fmt_interval(value: tuple[float, float, float] | None) -> str:
    """``0.85 [0.81, 0.88]``, or ``-`` for no value."""
    return "-" if value is None else f"{value[0]:.2f} [{value[1]:.2f}, {value[2]:.2f}]"


def fmt_difference(x: tuple, nd: int = 2) -> str:
    """A paired difference ``(mean, low, high, n)`` as ``+1.23 [+0.45, +2.01]``, bold when the interval
    excludes 0; ``-`` without pairs, the mean alone when the interval is undefined (one pair)."""
    mean, low, high, n = x
    if n == 0:
        return "-"
    if not math.isfinite(low):
        return f"{mean:+.{nd}f}"
    mark = "**" if low > 0 or high < 0 else ""  # the interval excludes 0
    return f"{mark}{mean:+.{nd}f} [{low:+.{nd}f}, {high:+.{nd}f}]{mark}"
