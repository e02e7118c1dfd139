"""Statistics of the comparison: Welch's two-sided t-test (docs/model.md §7), a paired t-test beside it, the
paper's stars, and the seed-level statistics of several training seeds: Welch's test on the per-seed means, a two-level
bootstrap interval of the difference (seeds, then contexts) and Holm's correction over a family of tests.

The tests are scipy's; only samples without spread are decided here (scipy gives nan, or a huge t from rounding).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.stats import ttest_1samp, ttest_ind, ttest_rel

#: (threshold, stars), the paper's Fig. 4: * p<0.1, ** p<0.05, *** p<0.01, **** p<0.001
STARS = ((0.001, "****"), (0.01, "***"), (0.05, "**"), (0.1, "*"))
#: the seed-level bootstrap: resamples and the two-sided level of its percentile interval
RESAMPLES, LEVEL = 2000, 0.95


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof = 1; 0 for fewer than two values)."""
    n = len(values)
    mean = math.fsum(values) / n
    if n < 2:
        return mean, 0.0
    return mean, math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))


def welch(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Welch's unequal-variance two-sample t-test: ``(t, degrees of freedom, two-sided p)``."""
    if len(a) < 2 or len(b) < 2:
        raise ValueError("each sample needs at least two values")
    if _constant(a) and _constant(b):
        return _no_spread(a[0] - b[0], float(len(a) + len(b) - 2))
    return _result(ttest_ind(a, b, equal_var=False))


def paired(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Paired two-sided t-test of ``a[i] - b[i]`` (the same contexts): ``(t, degrees of freedom, p)``."""
    if len(a) != len(b) or len(a) < 2:
        raise ValueError("a paired test needs two samples of the same length, at least two values")
    diffs = [x - y for x, y in zip(a, b)]
    if _constant(diffs):
        return _no_spread(diffs[0], float(len(a) - 1))
    return _result(ttest_rel(a, b))


def against_constant(a: Sequence[float], value: float) -> tuple[float, float, float]:
    """One-sample two-sided t-test of ``mean(a) == value``: ``(t, df, p)``; Welch's test when one side has no spread."""
    if len(a) < 2:
        raise ValueError("the sample needs at least two values")
    if _constant(a):
        return _no_spread(a[0] - value, float(len(a) - 1))
    return _result(ttest_1samp(a, value))


def seed_means(per_seed: Sequence[Sequence[float]]) -> list[float]:
    """Each training seed's mean over its contexts: the values a seed-level test compares."""
    return [math.fsum(values) / len(values) for values in per_seed]


def seed_stds(per_seed: Sequence[Sequence[float]]) -> list[float]:
    """Each training seed's standard deviation over its contexts (ddof = 1): how steady that seed's plans are."""
    return [mean_std(values)[1] for values in per_seed]


def seed_welch(a: Sequence[Sequence[float]], b: Sequence[Sequence[float]], *, b_fixed: bool = False
               ) -> tuple[float, float, float] | None:
    """Welch's test with the training seed as the unit: ``(t, df, p)`` on the per-seed means, or None.

    ``a`` and ``b`` are per-seed arrays over the same contexts. With ``b_fixed`` (a baseline, which is not
    trained) ``b``'s one mean is a constant and the test is Welch's with that side's variance 0, the
    one-sample t-test on ``a``'s seeds (df = seeds - 1). None where a side has too few seeds to test.
    """
    if b_fixed and len(b) == 1 and len(a) >= 2:
        return against_constant(seed_means(a), seed_means(b)[0])
    if len(a) < 2 or len(b) < 2:
        return None
    return welch(seed_means(a), seed_means(b))


def bootstrap_difference(a: Sequence[Sequence[float]], b: Sequence[Sequence[float]], *, rng: np.random.Generator,
                         resamples: int = RESAMPLES, level: float = LEVEL, statistic: str = "mean"
                         ) -> tuple[float, float]:
    """Two-level percentile bootstrap interval of ``mean(seed means of a) - mean(seed means of b)``.

    ``statistic="std"``: of the mean of the seeds' standard deviations over the contexts instead (ddof = 1
    on each resample), the difference in steadiness.

    Every seed of both contenders was evaluated on the same contexts, so each resample draws the contexts
    once (with replacement, shared by every seed of ``a`` and ``b``), then ``a``'s seeds and ``b``'s seeds
    with replacement, each side on its own; from ``rng`` in that order. Drawing the contexts apart for each
    seed would treat shared contexts as independent ones and add their whole spread, which the
    difference on the same contexts does not have, back into the interval.
    Shapes: a (S_a, C), b (S_b, C) -> (low, high)
    """
    if statistic not in ("mean", "std"):
        raise ValueError(f"statistic must be 'mean' or 'std', got {statistic!r}")
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError(f"per-seed arrays over the same contexts expected, got shapes {a.shape} and {b.shape}")
    n = a.shape[1]
    contexts = rng.integers(0, n, size=(resamples, n))
    # (resamples, C): how often each resample drew each context; a seed's mean on it is a weighted mean
    weights = np.bincount((np.arange(resamples)[:, None] * n + contexts).ravel(), minlength=resamples * n
                          ).reshape(resamples, n) / n

    def resampled(x: np.ndarray) -> np.ndarray:  # (resamples,): the mean of each resample's seed statistics
        per_seed = weights @ x.T  # (resamples, S): each seed on the resampled contexts
        if statistic == "std":
            per_seed = np.sqrt(np.maximum(weights @ (x ** 2).T - per_seed ** 2, 0.0) * n / max(n - 1, 1))
        seeds = rng.integers(0, x.shape[0], size=(resamples, x.shape[0]))
        return np.take_along_axis(per_seed, seeds, axis=1).mean(axis=1)

    diffs = resampled(a) - resampled(b)
    low, high = np.quantile(diffs, [(1 - level) / 2, (1 + level) / 2])
    return float(low), float(high)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values, in the given order: the k-th smallest times (m - k + 1), kept monotone."""
    adjusted = [0.0] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(sorted(range(len(pvalues)), key=lambda i: pvalues[i])):
        running = max(running, min(1.0, (len(pvalues) - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def _constant(values: Sequence[float]) -> bool:
    """Whether every value is the first: the standard error is exactly 0 (scipy's, rounded, may be 1e-17)."""
    return all(v == values[0] for v in values)


def _no_spread(diff: float, df: float) -> tuple[float, float, float]:
    """``(t, df, p)`` with standard error 0: p is 0 for a difference (t is +-inf), 1 for none (t is 0)."""
    return (math.copysign(math.inf, diff) if diff else 0.0), df, (0.0 if diff else 1.0)


def _result(test) -> tuple[float, float, float]:
    """scipy's ``TtestResult`` as ``(t, df, p)`` floats."""
    return float(test.statistic), float(test.df), float(test.pvalue)


def stars(p: float) -> str:
    """The paper's significance marks for a p-value ('' when p >= 0.1)."""
    return next((mark for threshold, mark in STARS if p < threshold), "")
