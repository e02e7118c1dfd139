"""Statistics of the comparison: Welch's two-sided t-test (SPEC), a paired t-test beside it, the paper's stars."""

from __future__ import annotations

import math
from collections.abc import Sequence

from scipy.special import stdtr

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
    ma, sa = mean_std(a)
    mb, sb = mean_std(b)
    va, vb = sa * sa / len(a), sb * sb / len(b)
    if va + vb == 0.0:
        return _t_test(ma - mb, 0.0, float(len(a) + len(b) - 2))
    return _t_test(ma - mb, math.sqrt(va + vb), (va + vb) ** 2 / (va * va / (len(a) - 1) + vb * vb / (len(b) - 1)))


def paired(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Paired two-sided t-test of ``a[i] - b[i]`` (the same contexts): ``(t, degrees of freedom, p)``."""
    if len(a) != len(b) or len(a) < 2:
        raise ValueError("a paired test needs two samples of the same length, at least two values")
    mean, sd = mean_std([x - y for x, y in zip(a, b)])
    return _t_test(mean, sd / math.sqrt(len(a)), float(len(a) - 1))


def _t_test(diff: float, se: float, df: float) -> tuple[float, float, float]:
    """``(t, df, two-sided p)`` of a difference with standard error ``se`` (0: p is 0, or 1 for no difference)."""
    if se == 0.0:
        return (math.copysign(math.inf, diff) if diff else 0.0), df, (0.0 if diff else 1.0)
    t = diff / se
    return t, df, float(2.0 * stdtr(df, -abs(t)))


def stars(p: float) -> str:
    """The paper's significance marks for a p-value ('' when p >= 0.1)."""
    return next((mark for threshold, mark in STARS if p < threshold), "")
