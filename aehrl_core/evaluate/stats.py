"""Statistics of the comparison: Welch's two-sided t-test (SPEC), a paired t-test beside it, the paper's stars.

Both tests are scipy's; only samples without spread are decided here (scipy gives nan, or a huge t from rounding).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from scipy.stats import ttest_ind, ttest_rel

#: (threshold, stars), the paper's Fig. 4: * p<0.1, ** p<0.05, *** p<0.01, **** p<0.001
STARS = ((0.001, "****"), (0.01, "***"), (0.05, "**"), (0.1, "*"))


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
