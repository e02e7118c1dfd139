"""The upper bound beside every result: evaluate, compare, the chart, simulate, and its absence."""

from __future__ import annotations

import csv
import json

import pytest

from aehrl_core.evaluate.compare import compare, comparison_rows, markdown_table
from aehrl_core.evaluate.contenders import Contender
from aehrl_core.evaluate.report import FORMAT, summarise
from aehrl_core.evaluate.runner import evaluate
from helpers import EXAMPLES, run_cli


class WithoutBound:
    """A scenario that does not offer the optional ``upper_bound`` hook (everything else delegated)."""

    def __init__(self, inner) -> None:
        self._inner = inner

    def __getattr__(self, name: str):
        if name == "upper_bound":
            raise AttributeError(name)
        return getattr(self._inner, name)


def _per_context(scores, bounds=None):
    out = {"expected": scores, "normalised": [s / 100 for s in scores], "sampled": scores,
           "makespan": [10.0] * len(scores), "seconds": [0.001] * len(scores)}
    if bounds is not None:
        out["bound"] = bounds
    return out


def test_summary_ratio_is_the_mean_of_per_context_ratios():
    s = summarise(_per_context([50.0, 30.0, 0.0], [100.0, 40.0, 0.0]))
    assert s["bound_mean"] == pytest.approx(140.0 / 3)
    assert s["ratio_to_bound"] == pytest.approx((0.5 + 0.75) / 2)  # a bound of 0 (nothing can score) is left out
    assert "bound_mean" not in summarise(_per_context([1.0, 2.0])) and "ratio_to_bound" not in summarise(
        _per_context([1.0, 2.0]))


def _report(tmp_path, bounds):
    entries = [{**Contender("RA", "baseline", "random").row(),
                "per_context": (pc := _per_context([10.0, 20.0, 15.0, 5.0], bounds)), "summary": summarise(pc)},
               {**Contender("greedy", "baseline", "greedy").row(),
                "per_context": (pc := _per_context([60.0, 80.0, 90.0, 50.0], bounds)), "summary": summarise(pc)}]
    path = tmp_path / f"r{bounds is None}.json"
    path.write_text(json.dumps({"format": FORMAT, "setting": "setting_a", "episodes": 4, "seed": 0,
                                "contenders": entries}))
    return path


def test_compare_reports_ratio_to_bound_and_the_mean_bound(tmp_path):
    done = compare([_report(tmp_path, [100.0, 100.0, 100.0, 100.0])], tmp_path / "out")["setting_a"]
    rows = {r["model"]: r for r in done["rows"]}
    assert rows["greedy"]["ratio_to_bound"] == pytest.approx(0.7)
    assert rows["RA"]["ratio_to_bound"] == pytest.approx(0.125)
    assert rows["greedy"]["bound"] == 100.0
    md = done["markdown"]
    assert "| APS ± std | ÷ bound |" in md and "upper bound on the score 100.0" in md
    assert "| greedy | 1 | 70.0 ± 18.3 | 0.700 |" in md
    assert done["chart"].data["bound"] == 100.0
    with open(tmp_path / "out" / "comparison.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert float(table[-1]["ratio_to_bound"]) == pytest.approx(0.7) and float(table[-1]["bound"]) == 100.0


def test_reports_without_bounds_compare_with_a_blank_column(tmp_path):
    done = compare([_report(tmp_path, None)], tmp_path / "out")["setting_a"]
    assert all(r["ratio_to_bound"] is None and r["bound"] is None for r in done["rows"])
    assert "no upper bound" in done["markdown"] and "| greedy | 1 | 70.0 ± 18.3 |  |" in done["markdown"]
    assert done["chart"].data["bound"] is None
    assert markdown_table("x", comparison_rows({}), 4).count("\n") == 4  # header only: no rows, no crash


def test_evaluate_carries_the_bound_and_tolerates_a_scenario_without_one(setting_a, tmp_path):
    report = evaluate(["random", "greedy"], setting_a, episodes=3, out=tmp_path / "e.json", tracking=False,
                      progress=False, workers=0)
    bounds = [setting_a.upper_bound(setting_a.context("evaluation", 0, n)) for n in range(3)]
    for entry in report["contenders"]:
        assert entry["per_context"]["bound"] == pytest.approx(bounds)
        ratios = [e / b for e, b in zip(entry["per_context"]["expected"], bounds)]
        assert entry["summary"]["ratio_to_bound"] == pytest.approx(sum(ratios) / 3)
        assert entry["summary"]["ratio_to_bound"] < 1.0

    bare = evaluate(["random"], WithoutBound(setting_a), episodes=3, out=tmp_path / "bare.json", tracking=False,
                    progress=False, workers=0)
    entry = bare["contenders"][0]
    assert "bound" not in entry["per_context"] and "ratio_to_bound" not in entry["summary"]
    assert entry["summary"]["aps"] == pytest.approx(report["contenders"][0]["summary"]["aps"])


def test_simulate_prints_the_bound_beside_the_score():
    stem = EXAMPLES / "01-one-human-one-robot"
    proc = run_cli("simulate", f"{stem}.context.json", f"{stem}.plan.json")
    assert proc.returncode == 0, proc.stderr
    # one UAV, one medium POI, H1 (high tier): an upper_medium image classified by H1 at best,
    # 25 (2 (0.5 + sin 0.5 sin 0.7 1.003702 F_s(65)) - 1) = 15.3456, against the plan's 9.7735
    assert "upper bound     15.3456  (score / bound 0.637;" in proc.stdout
    data = json.loads(run_cli("simulate", f"{stem}.context.json", f"{stem}.plan.json", "--json").stdout)
    assert data["upper_bound"] == pytest.approx(15.3456, abs=1e-4) and data["expected"] < data["upper_bound"]
