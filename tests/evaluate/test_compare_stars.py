"""Stars (docs/model.md §7) mark a significant lead of AeHRL, never a significant lag.

Hand numbers: AeHRL4 [10, 12, 14, 16] and RA [100, 102, 104, 106] have means 13 and 103 and the same
sample variance 20/3, so Welch's t = -90 / sqrt(2 * (20/3) / 4) = -49.295 on df = 6 (p ~ 5e-9, which
would be ****): AeHRL4 is far *behind* RA and gets no stars. Shifted by +180 it is as far ahead: ****.
"""

from __future__ import annotations

import pytest

from aehrl_core.evaluate.compare import comparison_rows, markdown_table


def entry(values):
    from aehrl_core.evaluate.report import summarise

    per_context = {"expected": values, "normalised": [v / 1000 for v in values], "sampled": values,
                   "makespan": [1000.0] * len(values), "seconds": [0.01] * len(values)}
    return {"summary": summarise(per_context), "per_context": per_context}


RA = [100.0, 102.0, 104.0, 106.0]
BEHIND = [10.0, 12.0, 14.0, 16.0]
AHEAD = [v + 180.0 for v in BEHIND]  # 193 vs 103: +90


def aehrl_row(rows):
    return next(r for r in rows if r["model"] == "AeHRL4")


def test_aehrl_far_behind_gets_no_stars():
    rows = comparison_rows({"RA": entry(RA), "AeHRL4": entry(BEHIND)})
    test = aehrl_row(rows)["tests"]["RA"]
    assert test["t"] == pytest.approx(-49.295030, rel=1e-6) and test["df"] == pytest.approx(6.0)
    assert test["p"] < 1e-3 and test["diff"] == pytest.approx(-90.0)
    assert test["stars"] == ""
    table = markdown_table("setting_a", rows, 4)
    assert "-90.0 (p=" in table and "*" not in table.split("\n| AeHRL4")[1].split("\n")[0]


def test_aehrl_far_ahead_gets_four_stars():
    rows = comparison_rows({"RA": entry(RA), "AeHRL4": entry(AHEAD)})
    test = aehrl_row(rows)["tests"]["RA"]
    assert test["t"] == pytest.approx(49.295030, rel=1e-6) and test["diff"] == pytest.approx(90.0)
    assert test["stars"] == "****"
    assert "+90.0 **** (p=" in markdown_table("setting_a", rows, 4)


def test_stars_per_opponent_ahead_of_one_behind_the_other():
    # ahead of RA (193 vs 103), behind AtRL (283 vs 193): stars against RA only
    rows = comparison_rows({"RA": entry(RA), "AtRL": entry([v + 90.0 for v in AHEAD]), "AeHRL4": entry(AHEAD)})
    tests = aehrl_row(rows)["tests"]
    assert tests["RA"]["stars"] == "****" and tests["AtRL"]["stars"] == ""
    assert tests["AtRL"]["diff"] == pytest.approx(-90.0)


def test_every_ratio_is_to_the_local_search_of_the_largest_budget():
    # 500 calls score 100, 8000 calls 200: a row's ÷ local_search divides by the 8000 (listed second)
    rows = comparison_rows({"AeHRL4": entry(AHEAD), "local_search@500": entry([100.0] * 4),
                            "local_search@8000": entry([200.0] * 4)})
    assert {r["model"]: r["ratio_to_local_search"] for r in rows} == pytest.approx(
        {"AeHRL4": 193.0 / 200.0, "local_search@500": 0.5, "local_search@8000": 1.0})
    plain = comparison_rows({"local_search@2000": entry([100.0] * 4), "local_search": entry([200.0] * 4)})
    assert {r["model"]: r["ratio_to_local_search"] for r in plain} == pytest.approx(
        {"local_search@2000": 0.5, "local_search": 1.0})  # no budget named: the scenario's default, the largest
