"""The comparison's statistics (docs/model.md §7): Welch's two-sided t-test, the paper's stars, ddof = 1."""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest
from scipy import stats as scipy_stats

from aehrl_core.evaluate.stats import mean_std, paired, stars, welch

SAMPLES = {
    "equal sizes": ([12.1, 14.3, 11.8, 15.2, 13.0], [10.4, 9.8, 11.1, 10.0, 12.2]),
    "unequal sizes and variances": ([301.0, 288.5, 312.2, 295.4, 305.1, 299.9, 310.0, 287.3],
                                    [250.0, 320.0, 180.5, 275.3]),
    "b larger": ([1.0, 2.0, 3.0], [4.0, 6.5, 5.5, 8.0, 7.1, 6.6]),
    "nearly equal": ([0.50, 0.52, 0.49, 0.51], [0.505, 0.515, 0.495, 0.50, 0.51]),
}


def _seeded(n_a: int, n_b: int, shift: float, scale_b: float, seed: int):
    rng = np.random.default_rng(seed)
    return list(rng.normal(100.0, 15.0, n_a)), list(rng.normal(100.0 + shift, 15.0 * scale_b, n_b))


SAMPLES |= {"500 vs 500 (the protocol's size)": _seeded(500, 500, 3.0, 1.0, 1),
            "30 vs 200, b four times wider": _seeded(30, 200, -5.0, 4.0, 2)}


@pytest.mark.parametrize("name", SAMPLES)
def test_welch_agrees_with_scipy(name):
    a, b = SAMPLES[name]
    t, df, p = welch(a, b)
    ref = scipy_stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic, rel=1e-10)
    assert p == pytest.approx(ref.pvalue, rel=1e-8, abs=1e-300)
    assert df == pytest.approx(ref.df, rel=1e-10)


def test_welch_is_antisymmetric_and_two_sided():
    a, b = SAMPLES["unequal sizes and variances"]
    t_ab, df_ab, p_ab = welch(a, b)
    t_ba, df_ba, p_ba = welch(b, a)
    assert t_ba == pytest.approx(-t_ab) and df_ba == pytest.approx(df_ab) and p_ba == pytest.approx(p_ab)
    assert 0.0 < p_ab < 1.0


def test_welch_of_two_constant_samples():
    assert welch([5.0, 5.0], [5.0, 5.0, 5.0])[2] == 1.0
    t, _, p = welch([6.0, 6.0], [5.0, 5.0])
    assert t == math.inf and p == 0.0
    # scipy alone rounds the spread of [0.1] * 3 to ~1e-17 and answers t = -4.6e15, p = 1.8e-46
    assert welch([0.1] * 3, [0.2] * 3) == (-math.inf, 4.0, 0.0)


def test_welch_needs_two_values_per_sample():
    with pytest.raises(ValueError, match="at least two"):
        welch([1.0], [1.0, 2.0])


@pytest.mark.parametrize("p, marks", [(0.0009, "****"), (0.009, "***"), (0.04, "**"), (0.09, "*"), (0.2, ""),
                                      (0.001, "***"), (0.01, "**"), (0.05, "*"), (0.1, ""), (0.0, "****")])
def test_stars_thresholds_of_the_paper(p, marks):
    # * p<0.1, ** p<0.05, *** p<0.01, **** p<0.001: strict inequalities, so a p on a threshold gets fewer stars
    assert stars(p) == marks


def test_mean_std_uses_ddof_one():
    values = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]
    mean, std = mean_std(values)
    assert mean == 5.0
    assert std == pytest.approx(statistics.stdev(values)) == pytest.approx(np.std(values, ddof=1))
    assert std != pytest.approx(np.std(values))  # the population std is 2.0, the sample std 2.138
    assert mean_std([3.5]) == (3.5, 0.0)


def test_paired_agrees_with_scipy_and_sees_what_welch_cannot():
    rng = np.random.default_rng(5)
    context = rng.normal(600.0, 220.0, 500)  # most of the spread is the context, shared by both
    a, b = list(context + 10.0 + rng.normal(0, 20, 500)), list(context + rng.normal(0, 20, 500))
    t, df, p = paired(a, b)
    ref = scipy_stats.ttest_rel(a, b)
    assert t == pytest.approx(ref.statistic, rel=1e-10) and df == 499
    assert p == pytest.approx(ref.pvalue, rel=1e-8, abs=1e-300)
    assert p < 1e-10 < 0.1 < welch(a, b)[2]
    with pytest.raises(ValueError, match="same length"):
        paired(a, b[:-1])
    assert paired([1.0, 2.0], [1.0, 2.0]) == (0.0, 1.0, 1.0)
