"""Seed-level statistics: the training seed as the unit of ``aehrl compare``.

Hand numbers used below. Per-seed arrays over three contexts:
A = [[10, 12, 14], [11, 13, 15], [9, 12, 12]] has seed means 12, 13, 11 (variance 1);
B = [[8, 9, 10], [10, 10, 13], [7, 8, 9]] has seed means 9, 11, 8 (variance 7/3).
Welch: t = (12 - 28/3) / sqrt(1/3 + 7/9) = 2.5298, df = (10/9)^2 / ((1/3)^2/2 + (7/9)^2/2) = 3.4483.
Holm on p = [0.01, 0.04, 0.03]: sorted 0.01, 0.03, 0.04 times 3, 2, 1 = 0.03, 0.06, 0.04, kept monotone:
[0.03, 0.06, 0.06].
"""

from __future__ import annotations

import csv
import json
import math
import zlib

import numpy as np
import pytest
from scipy import stats as scipy_stats

from aehrl_core.evaluate.compare import ONE_SEED, compare, comparison_rows, load_reports, markdown_table, verdicts
from aehrl_core.evaluate.report import FORMAT, summarise
from aehrl_core.evaluate.stats import bootstrap_difference, holm, seed_means, seed_welch, stars
from helpers import run_cli

A = [[10.0, 12.0, 14.0], [11.0, 13.0, 15.0], [9.0, 12.0, 12.0]]
B = [[8.0, 9.0, 10.0], [10.0, 10.0, 13.0], [7.0, 8.0, 9.0]]


# --------------------------------------------------------------------------- Welch across seeds

def test_seed_welch_is_welch_on_the_per_seed_means():
    assert seed_means(A) == [12.0, 13.0, 11.0] and seed_means(B) == [9.0, 11.0, 8.0]
    t, df, p = seed_welch(A, B)
    assert t == pytest.approx((12 - 28 / 3) / math.sqrt(1 / 3 + 7 / 9), rel=1e-12)
    assert df == pytest.approx((10 / 9) ** 2 / ((1 / 3) ** 2 / 2 + (7 / 9) ** 2 / 2), rel=1e-12)
    ref = scipy_stats.ttest_ind([12.0, 13.0, 11.0], [9.0, 11.0, 8.0], equal_var=False)
    assert (t, df, p) == pytest.approx((ref.statistic, ref.df, ref.pvalue), rel=1e-12)
    # the per-context test on the same numbers pools 9 against 9 values: another test, another p
    assert p != pytest.approx(scipy_stats.ttest_ind(sum(A, []), sum(B, []), equal_var=False).pvalue, rel=1e-3)


def test_one_seed_gives_no_seed_level_test():
    assert seed_welch(A[:1], B) is None and seed_welch(A, B[:1]) is None


def test_a_baseline_is_a_constant_one_sample_test():
    # RA is not trained: its one mean (9) is a constant, Welch's test with that side's variance 0
    t, df, p = seed_welch(A, B[:1], b_fixed=True)
    ref = scipy_stats.ttest_1samp([12.0, 13.0, 11.0], 9.0)
    assert (t, df, p) == pytest.approx((ref.statistic, 2.0, ref.pvalue), rel=1e-12)
    assert t == pytest.approx(3.0 / (1.0 / math.sqrt(3.0)))
    assert seed_welch(A[:1], B[:1], b_fixed=True) is None  # one seed of the learned side: still no test


# --------------------------------------------------------------------------- Holm

@pytest.mark.parametrize("p, adjusted", [
    ([0.01, 0.04, 0.03], [0.03, 0.06, 0.06]),
    ([0.001, 0.2, 0.03, 0.04], [0.004, 0.2, 0.09, 0.09]),  # 0.04 x 2 = 0.08 is raised to 0.09 (monotone)
    ([0.6, 0.7], [1.0, 1.0]),  # capped at 1
    ([0.02], [0.02]),
    ([], []),
])
def test_holm_by_hand(p, adjusted):
    assert holm(p) == pytest.approx(adjusted, rel=1e-12)


# --------------------------------------------------------------------------- two-level bootstrap

def _reference_interval(a, b, seed, resamples, level):
    """The same draws as the module (the contexts, a's seeds, b's seeds), aggregated in loops."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    rng = np.random.default_rng(seed)
    contexts = rng.integers(0, a.shape[1], size=(resamples, a.shape[1]))
    seeds = [rng.integers(0, x.shape[0], size=(resamples, x.shape[0])) for x in (a, b)]
    diffs = [np.mean([np.mean(a[k][contexts[r]]) for k in seeds[0][r]])
             - np.mean([np.mean(b[k][contexts[r]]) for k in seeds[1][r]]) for r in range(resamples)]
    return tuple(np.percentile(diffs, [50 * (1 - level), 50 * (1 + level)]))


def _noisy(n_seeds, n_contexts, shift, seed):
    """Per-seed scores on shared contexts (spread 30): a shift, seed noise (0.2), seed x context noise (5)."""
    contexts = np.random.default_rng(0).normal(100.0, 30.0, n_contexts)
    rng = np.random.default_rng(seed)
    return [list(contexts + shift + rng.normal(0.0, 0.2) + rng.normal(0.0, 5.0, n_contexts)) for _ in range(n_seeds)]


def test_bootstrap_matches_a_direct_reimplementation():
    a, b = _noisy(4, 30, 5.0, 1), _noisy(3, 30, 0.0, 2)
    got = bootstrap_difference(a, b, rng=np.random.default_rng(7), resamples=300, level=0.9)
    assert got == pytest.approx(_reference_interval(a, b, 7, 300, 0.9), rel=1e-12)


def test_bootstrap_contains_the_estimate_and_narrows():
    a, b = _noisy(3, 20, 10.0, 3), _noisy(3, 20, 0.0, 4)
    estimate = np.mean(seed_means(a)) - np.mean(seed_means(b))
    low, high = bootstrap_difference(a, b, rng=np.random.default_rng(0))
    assert low < estimate < high
    half_low, half_high = bootstrap_difference(a, b, rng=np.random.default_rng(0), level=0.5)
    assert low < half_low < half_high < high  # a 50 % interval lies inside the 95 % one
    wide = high - low
    a, b = _noisy(3, 500, 10.0, 3), _noisy(3, 500, 0.0, 4)
    low, high = bootstrap_difference(a, b, rng=np.random.default_rng(0))
    assert high - low < wide / 2  # 25 times the contexts: the context level's share shrinks ~5-fold


def test_bootstrap_keeps_the_contexts_shared():
    # B is A minus 20 on every context of every seed: the contexts' spread (std ~ 240) cancels, as in the
    # seed-level test, and only the seeds' spread is left: each side's drawn seeds average within +-1
    a = [[c + offset for c in [100.0, 300.0, 500.0, 700.0]] for offset in (20.0, 21.0, 19.0)]
    b = [[v - 20.0 for v in seed] for seed in a]
    low, high = bootstrap_difference(a, b, rng=np.random.default_rng(0))
    assert 18.0 <= low < 20.0 < high <= 22.0
    with pytest.raises(ValueError, match="same contexts"):
        bootstrap_difference(a, [seed[:3] for seed in b], rng=np.random.default_rng(0))


def test_bootstrap_of_a_model_against_itself_is_around_zero():
    a = _noisy(5, 40, 0.0, 5)
    low, high = bootstrap_difference(a, a, rng=np.random.default_rng(11))
    assert low < 0.0 < high and abs(low + high) < 0.25 * (high - low)
    assert bootstrap_difference(a, a, rng=np.random.default_rng(11)) == (low, high)  # same seed, same interval


# --------------------------------------------------------------------------- compare() end to end

CONTEXTS = [100.0, 300.0, 500.0, 700.0]  # a wide spread between contexts, as in the real settings
#: per-seed offsets over the contexts: AeHRL4 leads HRL4 by 20 (seed p = 0.0096, *** before Holm's correction,
#: ** after it), trails AtRL by 25 (p = 0.011: significant, but behind)
OFFSETS = {"AeHRL4": [20.0, 21.0, 19.0], "HRL4": [0.0, 4.0, -4.0], "AtRL": [45.0, 40.0, 50.0]}
RA = [10.0, 20.0, 30.0, 40.0]


def _contender(label, kind, source, expected):
    per_context = {"expected": expected, "normalised": [v / 1000 for v in expected], "sampled": expected,
                   "makespan": [1000.0] * len(expected), "seconds": [0.01] * len(expected)}
    return {"label": label, "kind": kind, "source": source, "budget": None, "samples": 1,
            "summary": summarise(per_context), "per_context": per_context}


def _report(path, contenders):
    path.write_text(json.dumps({"format": FORMAT, "setting": "setting_a", "seed": 0, "episodes": len(CONTEXTS),
                                "contenders": contenders}))
    return path


def _per_seed(label):
    return [[c + offset for c in CONTEXTS] for offset in OFFSETS[label]]


def _reports(tmp_path, seeds=3):
    """One report per training seed (as ``aehrl sweep`` writes them), the baseline in its own report."""
    paths = [_report(tmp_path / f"s{k}.json", [_contender(label, "learned", f"cells/{label}-s{k}", _per_seed(label)[k])
                                               for label in OFFSETS]) for k in range(seeds)]
    return paths + [_report(tmp_path / "ra.json", [_contender("RA", "baseline", "random", RA)])]


def test_compare_tests_seeds_not_contexts(tmp_path):
    done = compare(_reports(tmp_path), tmp_path / "out", seed=3)["setting_a"]
    tests = next(r for r in done["rows"] if r["model"] == "AeHRL4")["tests"]
    means = {label: [np.mean(s) for s in _per_seed(label)] for label in OFFSETS}  # 420/421/419, 400/404/396, 445/440/450
    assert means["AeHRL4"] == [420.0, 421.0, 419.0]
    for other in ("HRL4", "AtRL"):
        ref = scipy_stats.ttest_ind(means["AeHRL4"], means[other], equal_var=False)
        assert (tests[other]["seed_t"], tests[other]["seed_p"]) == pytest.approx((ref.statistic, ref.pvalue), rel=1e-10)
        assert tests[other]["seeds"] == (3, 3)
        pooled = scipy_stats.ttest_ind(sum(_per_seed("AeHRL4"), []), sum(_per_seed(other), []), equal_var=False)
        assert tests[other]["p"] == pytest.approx(pooled.pvalue, rel=1e-10)  # per-context: secondary
    ref_ra = scipy_stats.ttest_1samp(means["AeHRL4"], np.mean(RA))
    assert tests["RA"]["seed_p"] == pytest.approx(ref_ra.pvalue, rel=1e-10) and tests["RA"]["seeds"] == (3, 1)
    assert tests["HRL4"]["seed_diff"] == pytest.approx(20.0) and tests["AtRL"]["seed_diff"] == pytest.approx(-25.0)
    # the contexts' spread (std ~ 240) hides a lead of 20 from the per-context test; the seeds show it
    assert tests["HRL4"]["p"] > 0.5 and tests["HRL4"]["seed_p"] == pytest.approx(0.009642, rel=1e-3)
    family = [tests[o]["seed_p"] for o in ("RA", "AtRL", "HRL4")]  # RA smallest, then HRL4, then AtRL
    order = np.argsort(family)
    by_hand = np.maximum.accumulate([family[i] * (3 - k) for k, i in enumerate(order)])
    for k, i in enumerate(order):
        assert tests[("RA", "AtRL", "HRL4")[i]]["p_holm"] == pytest.approx(min(1.0, by_hand[k]), rel=1e-12)
    assert tests["HRL4"]["p_holm"] == pytest.approx(2 * tests["HRL4"]["seed_p"])  # second smallest of three
    assert tests["HRL4"]["stars"] == stars(tests["HRL4"]["p_holm"]) == "**" and stars(tests["HRL4"]["seed_p"]) == "***"
    assert tests["AtRL"]["p_holm"] < 0.1 and tests["AtRL"]["stars"] == ""  # significant, but AtRL is ahead
    assert tests["RA"]["stars"] == "****"
    for other in ("RA", "AtRL", "HRL4"):
        low, high = tests[other]["ci"]
        assert low < tests[other]["seed_diff"] < high
    md = done["markdown"]
    row = md.split("\n| AeHRL4 |")[1].split("\n")[0]
    assert f"+20.0 ** [{tests['HRL4']['ci'][0]:+.1f}, {tests['HRL4']['ci'][1]:+.1f}] (Holm p=" in row
    assert "3 vs 3 seeds" in row and "3 vs 1 seeds" in row and ONE_SEED not in row
    assert f"+20.0 (p={tests['HRL4']['p']:.2g}, paired p=" in row  # per-context cell, without the stars
    assert "| vs RA (seeds) |" in md and "| vs RA (contexts) |" in md and "95% two-level bootstrap" in md
    with open(tmp_path / "out" / "comparison.csv", newline="") as fh:
        table = {r["model"]: r for r in csv.DictReader(fh)}
    assert table["AeHRL4"]["seeds"] == "3" and table["RA"]["seeds"] == "1"
    assert float(table["AeHRL4"]["p_holm_vs_HRL4"]) == pytest.approx(tests["HRL4"]["p_holm"])
    assert float(table["AeHRL4"]["ci_low_vs_AtRL"]) == pytest.approx(tests["AtRL"]["ci"][0])
    assert table["AeHRL4"]["stars_vs_HRL4"] == "**" and table["HRL4"]["p_holm_vs_RA"] == ""


def test_the_bootstrap_seed_is_threaded(tmp_path):
    reports = _reports(tmp_path)
    ci = {s: comparison_rows(load_reports(reports)["setting_a"]["contenders"], seed=s)[0]["tests"]["HRL4"]["ci"]
          for s in (3, 4)}
    again = compare(reports, tmp_path / "out", seed=3)["setting_a"]["rows"][0]["tests"]["HRL4"]["ci"]
    assert ci[3] == again and ci[3] != ci[4]
    proc = run_cli("compare", *map(str, reports), "--out", str(tmp_path / "cli"), "--seed", "4")  # and the CLI's
    assert proc.returncode == 0, proc.stderr
    with open(tmp_path / "cli" / "comparison.csv", newline="") as fh:
        row = next(r for r in csv.DictReader(fh) if r["model"] == "AeHRL4")
    assert (float(row["ci_low_vs_HRL4"]), float(row["ci_high_vs_HRL4"])) == pytest.approx(tuple(ci[4]), rel=1e-12)
    key = zlib.crc32(b"AeHRL4 vs HRL4")  # each comparison's own stream: the interval of one pair alone
    assert ci[3] == bootstrap_difference(_per_seed("AeHRL4"), _per_seed("HRL4"),
                                         rng=np.random.default_rng([3, key]))


def test_one_seed_keeps_todays_table_and_says_so(tmp_path):
    done = compare(_reports(tmp_path, seeds=1), tmp_path / "out")["setting_a"]
    tests = next(r for r in done["rows"] if r["model"] == "AeHRL4")["tests"]
    assert all("seed_p" not in t and "p_holm" not in t and "ci" not in t for t in tests.values())
    # 4 contexts against 4: the per-context Welch test decides, p = 0.055 (t = 3.06, df = 3.0)
    assert tests["RA"]["p"] == pytest.approx(0.05482, rel=1e-3) and tests["RA"]["stars"] == "*"
    row = done["markdown"].split("\n| AeHRL4 |")[1].split("\n")[0]
    assert row.count(ONE_SEED) == 3 and "Holm" not in row
    assert "| +395.0 * (p=0.055, paired p=" in row


def test_a_rival_with_one_seed_is_left_out_of_the_family():
    entry = {label: {**_contender(label, "learned", label, sum(_per_seed(label), [])), "per_seed": _per_seed(label)}
             for label in ("AeHRL4", "HRL4")}
    entry["AtRL"] = {**_contender("AtRL", "learned", "AtRL", _per_seed("AtRL")[0]), "per_seed": _per_seed("AtRL")[:1]}
    rows = comparison_rows(entry)
    tests = rows[0]["tests"]
    assert "seed_p" not in tests["AtRL"] and tests["AtRL"]["seeds"] == (3, 1)
    assert tests["HRL4"]["p_holm"] == pytest.approx(tests["HRL4"]["seed_p"])  # a family of one
    assert ONE_SEED in markdown_table("setting_a", rows, 4)


# ------------------------------------------------------------- steadiness (the paper: AeHRL deviates less)

def test_steadiness_is_welch_on_the_per_seed_deviations(tmp_path):
    # AeHRL4's seeds spread the contexts less than AtRL's: its scores are the contexts squeezed by about 0.8
    steady = {"AeHRL4": [[400 + k * (c - 400) + o for c in CONTEXTS] for k, o in ((0.8, 20.0), (0.78, 21.0),
                                                                                  (0.82, 19.0))],
              "AtRL": [[c + o + w for c, w in zip(CONTEXTS, wobble)] for o, wobble in
                       ((45.0, (0, 3, -3, 0)), (40.0, (2, 0, 0, -2)), (50.0, (0, 0, 5, 0)))]}
    paths = [_report(tmp_path / f"s{k}.json", [_contender(m, "learned", f"cells/{m}-s{k}", steady[m][k])
                                               for m in steady]) for k in range(3)]
    done = compare(paths, tmp_path / "out", seed=1)["setting_a"]
    test = next(r for r in done["rows"] if r["model"] == "AeHRL4")["tests"]["AtRL"]["std"]
    a_std = [np.std(s, ddof=1) for s in steady["AeHRL4"]]
    b_std = [np.std(s, ddof=1) for s in steady["AtRL"]]
    ref = scipy_stats.ttest_ind(a_std, b_std, equal_var=False)
    assert (test["t"], test["p"]) == pytest.approx((ref.statistic, ref.pvalue), rel=1e-10)
    assert test["diff"] == pytest.approx(np.mean(a_std) - np.mean(b_std)) and test["diff"] < -40
    assert test["p_holm"] == test["p"] and test["seeds"] == (3, 3)  # one AeHRL row: a family of one
    low, high = test["ci"]
    assert low < test["diff"] < high < 0
    md = done["markdown"]
    assert f"- AeHRL4 vs AtRL: {test['diff']:+.1f} [{low:+.1f}, {high:+.1f}] (Holm p=" in md
    with open(tmp_path / "out" / "comparison.csv", newline="") as fh:
        row = next(r for r in csv.DictReader(fh) if r["model"] == "AeHRL4")
    assert float(row["std_diff_vs_AtRL"]) == pytest.approx(test["diff"]) and row["std_ci_high_vs_AtRL"] != ""


def test_the_std_bootstrap_matches_a_direct_reimplementation():
    a, b = _noisy(4, 30, 5.0, 1), _noisy(3, 30, 0.0, 2)
    got = bootstrap_difference(a, b, rng=np.random.default_rng(7), resamples=300, level=0.9, statistic="std")
    a, b = np.asarray(a), np.asarray(b)
    rng = np.random.default_rng(7)
    contexts = rng.integers(0, 30, size=(300, 30))
    seeds = [rng.integers(0, x.shape[0], size=(300, x.shape[0])) for x in (a, b)]
    diffs = [np.mean([np.std(a[k][contexts[r]], ddof=1) for k in seeds[0][r]])
             - np.mean([np.std(b[k][contexts[r]], ddof=1) for k in seeds[1][r]]) for r in range(300)]
    assert got == pytest.approx(tuple(np.percentile(diffs, [5, 95])), rel=1e-9)
    with pytest.raises(ValueError, match="statistic"):
        bootstrap_difference(a, b, rng=np.random.default_rng(0), statistic="median")


def test_one_seed_gives_no_steadiness_test(tmp_path):
    done = compare(_reports(tmp_path, seeds=1), tmp_path / "out")["setting_a"]
    assert all("std" not in t for r in done["rows"] for t in r["tests"].values())
    assert "Steadiness" not in done["markdown"]


def test_each_claim_gets_its_verdict_from_the_seed_level_tests(tmp_path):
    done = compare(_reports(tmp_path), tmp_path / "out", seed=3)["setting_a"]
    tests = next(r for r in done["rows"] if r["model"] == "AeHRL4")["tests"]
    lines = verdicts(done["rows"])
    assert [line.split(":")[0] for line in lines] == [
        "- AeHRL4 above RA", "- AeHRL4 above AtRL", "- AeHRL4 above its ablation HRL4",
        "- AeHRL4 steadier than AtRL (a smaller APS deviation)"]
    assert "**holds**" in lines[0]  # far ahead of RA, Holm p far below 0.001
    assert tests["AtRL"]["ci"][1] < 0 and "**does not hold**" in lines[1]  # 25 behind, the interval below 0
    # 20 ahead of HRL4 with Holm p 0.019: significant at 0.05, not at the paper's 0.01
    assert 0.01 < tests["HRL4"]["p_holm"] < 0.05 and "**not separable at this budget**" in lines[2]
    assert "**not separable at this budget**" in lines[3]  # the same spread over the contexts on both sides
    assert f"(Δ APS {tests['HRL4']['seed_diff']:+.1f} [" in lines[2] and "the paper claims p<0.01)" in lines[2]
    assert "\n".join(lines) in done["markdown"]
    assert verdicts(compare(_reports(tmp_path, seeds=1), tmp_path / "one")["setting_a"]["rows"]) == []
