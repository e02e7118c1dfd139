"""The demo's table and plain reading: it fits 120 columns, and what the reading says is what the table says,
whichever way the numbers fall."""

from __future__ import annotations

import numpy as np
import pytest

from aehrl_core.evaluate import reading
from aehrl_core.evaluate.report import summarise
from reading_claims import disagreements

LEARNED = ("WP1", "AeHRL4", "AtHRL4", "HRL4", "AtRL")
BASELINES = ("RA", "greedy", "local_search@1500")


def contenders(means: dict[str, float], *, spread: float = 200.0, n: int = 100, seed: int = 0) -> dict:
    """Contenders of one evaluation on ``n`` shared contexts, each with the given mean APS (roughly) and a bound."""
    rng = np.random.default_rng(seed)
    bound = rng.uniform(600, 800, n)
    out = {}
    for name, mean in means.items():
        expected = np.clip(mean + spread * rng.standard_normal(n), 0, bound)
        per_context = {"expected": list(expected), "normalised": list(expected / 1200), "sampled": list(expected),
                       "makespan": [4000.0] * n, "seconds": [0.01] * n, "bound": list(bound)}
        out[name] = {"label": name, "kind": "learned" if name in LEARNED else "baseline",
                     "per_context": per_context, "summary": summarise(per_context)}
    return out


PAPERS_RUN = {"WP1": 590, "AeHRL4": 470, "AtHRL4": 455, "HRL4": 400, "AtRL": 480, "RA": 120, "greedy": 588,
              "local_search@1500": 640}


def printed(runs: dict) -> tuple[str, str]:
    return reading.table(runs, lead="WP1", setting="setting_a"), reading.wrapped(reading.reading(runs, lead="WP1"))


def test_the_table_fits_a_terminal_of_120_columns():
    table, paragraph = printed(contenders(PAPERS_RUN))
    assert max(len(line) for line in (table + paragraph).splitlines()) <= reading.WIDTH
    assert table.splitlines()[5].startswith("| local_search@1500 |")  # highest APS first
    assert "| WP1 vs it | AeHRL4 vs it |" in table  # the lead planner's gaps, then the paper's model's
    assert table.count("\n| ") == 1 + len(PAPERS_RUN)


@pytest.mark.parametrize("means", [
    PAPERS_RUN,
    {**PAPERS_RUN, "WP1": 700},  # the lead planner ahead of everything
    {**PAPERS_RUN, "WP1": 300, "AeHRL4": 610},  # the paper's model the best learned one, the lead planner behind
    {**PAPERS_RUN, "AeHRL4": 300},  # AeHRL4 behind its ablations
    {name: 500.0 for name in PAPERS_RUN},  # nothing separable
], ids=["search-leads", "lead-planner-leads", "aehrl4-leads", "aehrl4-behind", "all-level"])
def test_the_reading_says_what_the_table_says(means):
    runs = contenders(means)
    table, paragraph = printed(runs)
    assert disagreements(table, paragraph, runs) == []
    assert 3 <= len(reading.reading(runs, lead="WP1")) <= 4


def test_a_reading_of_other_numbers_disagrees_with_the_table():
    """The check has teeth: the reading of a run where greedy leads, held to the table of one where WP1 does."""
    runs = contenders({**PAPERS_RUN, "WP1": 700})
    other = contenders({**PAPERS_RUN, "WP1": 560, "AeHRL4": 300})
    table, _ = printed(runs)
    wrong = disagreements(table, reading.wrapped(reading.reading(other, lead="WP1")), runs)
    assert any("leads" in w for w in wrong) and any("AeHRL4" in w for w in wrong)


def test_the_words_follow_the_numbers():
    ahead = reading.reading(contenders({**PAPERS_RUN, "WP1": 700, "local_search@1500": 560, "greedy": 540}),
                            lead="WP1")
    level = reading.reading(contenders({name: 500.0 for name in PAPERS_RUN}, spread=300), lead="WP1")
    assert ahead[0].startswith("WP1 leads") and ": significant (p=" in ahead[0]
    assert "above AtRL, the best of the paper's models" in ahead[1]
    assert ": not significant (p=" in level[0]
    assert not set(ahead) & set(level)  # no sentence is the same whatever the numbers


def test_gap_cells_star_only_where_ahead():
    g = reading.Gap("AeHRL4", "HRL4", 85.54, 0.0076)
    assert g.cell() == "+85.5 *** p=0.0076" and g.verdict() == "significant (p=0.0076)"
    assert reading.Gap("AeHRL4", "AtRL", -85.5, 0.0076).cell() == "-85.5 p=0.0076"
    assert reading.Gap("AeHRL4", "AtRL", 1.0, 0.5).verdict() == "not significant (p=0.5)"
