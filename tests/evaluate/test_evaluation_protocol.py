"""docs/model.md §7 checked from outside: every number an evaluation reports, against a fresh simulation of the plans.

Each contender's plans are made again here (the API's greedy and best-of-N plans, the baselines with the
evaluation's fixed per-context seeds, written from their definition, ``SeedSequence(seed, spawn_key=(4, n))``),
simulated afresh, and the scores recomputed from the per-task records: expected = sum of points x (2p - 1),
sampled = one ``rng.random()`` per POI in context order from ``SeedSequence(seed, spawn_key=(3, n))``, the
same draws for every contender. Then an evaluation stopped by Ctrl-C and run again: finished contexts are
kept as they were, and the numbers equal an uninterrupted evaluation's.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.evaluate import pool
from aehrl_core.evaluate.runner import evaluate
from aehrl_core.planning.decoding import Decoding
from helpers import TINY, run_cli

EPISODES, SEED, SAMPLES, BUDGET = 4, 7, 4, 40
SCORES = ("expected", "normalised", "sampled", "makespan")


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory, one_torch_thread):
    """A one-iteration AeHRL2: its greedy and sampled plans differ, which is all best-of-N needs."""
    out = tmp_path_factory.mktemp("checkpoint") / "aehrl2"
    return ae.train_model("aehrl2", "setting_a", iterations=1, seed=0, out=out, tracking=False, progress=False,
                          overrides=TINY).out


@pytest.fixture(scope="module")
def report(checkpoint, tmp_path_factory):
    out = tmp_path_factory.mktemp("evaluation") / "report.json"
    return evaluate([str(checkpoint), "random", "greedy", f"local_search@{BUDGET}"], "setting_a", episodes=EPISODES,
                    seed=SEED, samples=SAMPLES, out=out, workers=0, tracking=False, progress=False)


def _draw_seed(stream: int, n: int) -> int:
    return int(np.random.SeedSequence(SEED, spawn_key=(stream, n)).generate_state(1)[0])


def _scores(scenario, context, plan, n: int) -> dict[str, float]:
    """A fresh simulation of ``plan``, its scores recomputed from the task records (docs/model.md §4.5)."""
    result = scenario.simulate(context, plan)
    records = [result.tasks[t.id] for t in context.tasks]  # context order
    draws = np.random.default_rng(_draw_seed(3, n)).random(len(records))
    total = sum(r.points for r in records)
    expected = sum(r.points * (2 * r.p - 1) for r in records if r.scored)
    assert expected == pytest.approx(result.expected, abs=1e-9)
    sampled = sum((r.points if d < r.p else -r.points) for r, d in zip(records, draws) if r.scored)
    return {"expected": expected, "normalised": expected / total, "sampled": sampled, "makespan": result.makespan}


def _per_context(entry: dict) -> list[dict[str, float]]:
    return [{m: entry["per_context"][m][n] for m in SCORES} for n in range(EPISODES)]


def test_every_contender_scores_what_a_fresh_simulation_of_its_plans_scores(report, checkpoint, setting_a):
    entries = {c["label"]: c for c in report["contenders"]}
    assert sorted(entries) == sorted(["AeHRL2", f"AeHRL2 best-of-{SAMPLES}", "RA", "greedy",
                                      f"local_search@{BUDGET}"])
    contexts = [setting_a.context("evaluation", SEED, n) for n in range(EPISODES)]
    policy = ae.load_policy(checkpoint)
    plans = {"AeHRL2": [policy.assign(c) for c in contexts],  # greedy
             f"AeHRL2 best-of-{SAMPLES}": policy.assign_many(contexts, Decoding(samples=SAMPLES), seed=SEED)}
    for label, name, budget in (("RA", "random", None), ("greedy", "greedy", None),
                                (f"local_search@{BUDGET}", "local_search", BUDGET)):
        baseline = setting_a.plugins.baselines.get(name)
        plans[label] = [baseline(setting_a, c, seed=_draw_seed(4, n), budget=budget) for n, c in enumerate(contexts)]
    for label, entry in entries.items():
        fresh = [_scores(setting_a, c, p, n) for n, (c, p) in enumerate(zip(contexts, plans[label]))]
        assert _per_context(entry) == [pytest.approx(f, abs=1e-9) for f in fresh], label
        assert entry["summary"]["aps"] == pytest.approx(np.mean([f["expected"] for f in fresh]), abs=1e-9)
        assert entry["summary"]["aps_std"] == pytest.approx(np.std([f["expected"] for f in fresh], ddof=1), abs=1e-9)
        assert entry["summary"]["sampled_mean"] == pytest.approx(np.mean([f["sampled"] for f in fresh]), abs=1e-9)

    greedy, best = _per_context(entries["AeHRL2"]), _per_context(entries[f"AeHRL2 best-of-{SAMPLES}"])
    assert all(b["expected"] >= g["expected"] for b, g in zip(best, greedy))  # greedy is one of the N
    assert any(b["expected"] > g["expected"] for b, g in zip(best, greedy))  # and the samples do win somewhere
    # RA's seed is fixed per context: another seed gives other plans on the same contexts
    other = [setting_a.plugins.baselines.get("random")(setting_a, c, seed=_draw_seed(4, n) + 1)
             for n, c in enumerate(contexts)]
    assert [_scores(setting_a, c, p, n)["expected"] for n, (c, p) in enumerate(zip(contexts, other))] != \
        [row["expected"] for row in _per_context(entries["RA"])]


def test_an_interrupted_evaluate_resumes_and_reports_the_same_numbers(report, checkpoint, tmp_path, monkeypatch):
    out = tmp_path / "again.json"
    args = ["evaluate", checkpoint, "random", "greedy", f"local_search@{BUDGET}", "--episodes", EPISODES,
            "--seed", SEED, "--samples", SAMPLES, "--out", out, "--no-tracking", "--workers", 0, "--quiet"]
    plan_baseline = pool.run_baseline

    def ctrl_c(scenario, name, index, seed, budget):
        if name == "greedy" and index == 2:  # RA and the learned rows done, greedy half way
            raise KeyboardInterrupt
        return plan_baseline(scenario, name, index, seed, budget)

    monkeypatch.setattr(pool, "run_baseline", ctrl_c)
    stopped = run_cli(*args)
    assert stopped.returncode == 130 and "interrupted" in stopped.stderr
    parts = out.with_name(out.name + ".parts")
    kept = {(r["index"], r["expected"], r["seconds"]) for p in parts.glob("*.jsonl")
            for r in map(json.loads, p.read_text().splitlines())}
    assert len(kept) == 3 * EPISODES + 2 and not out.exists()
    monkeypatch.setattr(pool, "run_baseline", plan_baseline)

    done = run_cli(*args)
    assert done.returncode == 0, done.stderr
    again = json.loads(out.read_text())
    assert kept <= {(n, c["per_context"]["expected"][n], c["per_context"]["seconds"][n])
                    for c in again["contenders"] for n in range(EPISODES)}  # not planned (nor timed) again
    assert not parts.exists()
    assert [(c["label"], _per_context(c)) for c in again["contenders"]] == \
        [(c["label"], _per_context(c)) for c in report["contenders"]]


def test_a_long_evaluation_says_how_long_before_it_goes_on(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pool, "ANNOUNCE_S", 0.0)  # any contender counts as long
    timed = []
    plan_baseline = pool.run_baseline

    def first_timed(scenario, name, index, seed, budget):
        row = plan_baseline(scenario, name, index, seed, budget)
        timed.append((name, index, row["seconds"]))
        return row

    monkeypatch.setattr(pool, "run_baseline", first_timed)
    evaluate([f"local_search@{BUDGET}", "greedy"], "setting_a", episodes=3, seed=SEED, out=tmp_path / "e.json",
             workers=0, tracking=False, progress=False)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2 and timed[0][:2] == (f"local_search", 0)
    first = timed[0][2]
    assert lines[0] == (f"evaluate: local_search@{BUDGET} on 2 more contexts: about {2 * first:.0f} s "
                        f"({first:.1f} s a plan, 1 at a time); fewer --episodes or a smaller budget (NAME@CALLS) "
                        "is quicker")
    assert lines[1].startswith("evaluate: greedy on 2 more contexts: about ")
