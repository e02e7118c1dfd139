"""The surveillance baselines: greedy and local search make valid plans, keep to their budget,
are seeded, and rank as they should (random < greedy < local search)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.baselines.random import random_plan
from aehrl_core.domain.context import Context
from aehrl_core.plugins import default_plugins
from aehrl_surveillance.greedy import PACES, greedy
from aehrl_surveillance.local_search import local_search


@pytest.fixture(scope="module")
def contexts(setting_a):
    return list(setting_a.contexts("evaluation", 0, 10))


def expected(scenario, context, plan) -> float:
    return scenario.simulate(context, plan).expected


def count_simulations(monkeypatch, scenario) -> list[int]:
    """Count every simulation ``scenario`` runs (``expected`` and ``simulate`` both go through ``run``)."""
    calls = [0]
    run = scenario.run

    def counting(*args, **kwargs):
        calls[0] += 1
        return run(*args, **kwargs)

    monkeypatch.setattr(scenario, "run", counting)
    return calls


def test_both_are_registered_through_the_plugin_hook():
    names = default_plugins().baselines.names()
    assert {"random", "greedy", "local_search"} <= set(names)


@pytest.mark.parametrize("planner, kwargs", [(greedy, {}), (local_search, {"budget": 60})])
def test_plans_are_valid_and_cover_every_task_once(setting_a, contexts, planner, kwargs):
    context = contexts[0]
    plan = planner(setting_a, context, seed=3, **kwargs)
    indexed = setting_a.check(plan, context)  # raises on anything invalid
    assert sorted(a.task for a in plan.assignments) == sorted(t.id for t in context.tasks)
    assert all(len(indexed.choice[f.name]) == len(context.tasks) for f in setting_a.decision_fields)


@pytest.mark.parametrize("planner, kwargs", [(greedy, {}), (local_search, {"budget": 80})])
def test_same_seed_same_plan(setting_a, contexts, planner, kwargs):
    context = contexts[1]
    first = planner(setting_a, context, seed=7, **kwargs)
    assert planner(setting_a, context, seed=7, **kwargs) == first


def test_other_seeds_search_elsewhere(setting_a, contexts):
    context = contexts[1]
    plans = {json.dumps(local_search(setting_a, context, seed=s, budget=150).to_data()) for s in range(3)}
    assert len(plans) > 1


@pytest.mark.parametrize("budget", [1, 5, 57, 400])
def test_local_search_simulates_exactly_its_budget(setting_a, contexts, monkeypatch, budget):
    calls = count_simulations(monkeypatch, setting_a)
    local_search(setting_a, contexts[2], seed=0, budget=budget)
    assert calls[0] == budget


def test_local_search_rejects_an_empty_budget(setting_a, contexts):
    with pytest.raises(ValueError, match="budget"):
        local_search(setting_a, contexts[0], budget=0)


def test_greedy_simulates_only_a_handful_of_plans(setting_a, contexts, monkeypatch):
    calls = count_simulations(monkeypatch, setting_a)
    greedy(setting_a, contexts[0])
    assert calls[0] == 4 * len(PACES)  # its variants, scored by the scenario's own simulation


def test_greedy_beats_random_on_average(setting_a, contexts):
    rand = [expected(setting_a, c, random_plan(setting_a, c, seed=n)) for n, c in enumerate(contexts)]
    greed = [expected(setting_a, c, greedy(setting_a, c)) for c in contexts]
    assert np.mean(greed) > np.mean(rand) + 200  # measured: about 550 against 100


def test_local_search_with_a_small_budget_beats_greedy(setting_a, contexts):
    sample = contexts[:4]
    greed = [expected(setting_a, c, greedy(setting_a, c)) for c in sample]
    search = [expected(setting_a, c, local_search(setting_a, c, seed=0, budget=300)) for c in sample]
    # the greedy's plans are among the search's starts, so it never does worse on a context
    assert all(s >= g - 1e-9 for s, g in zip(search, greed))
    assert np.mean(search) > np.mean(greed)


def test_larger_settings_get_valid_plans():
    scenario = ae.load_scenario("setting_b")
    context = scenario.context("evaluation", 0, 0)
    for plan in (greedy(scenario, context), local_search(scenario, context, budget=40)):
        scenario.check(plan, context)
        assert expected(scenario, context, plan) > expected(scenario, context, random_plan(scenario, context))


def test_tiny_teams_get_plans(setting_a):
    context = Context.model_validate({
        "area": [100, 100], "base": [50, 50], "humans": [{"id": "H1", "cognitive": 0.5, "skill": 0.2}],
        "robots": [{"id": "R1", "type": "ugv"}], "tasks": [{"id": "T1", "x": 10, "y": 10, "difficulty": "hard"}]})
    for plan in (greedy(setting_a, context), local_search(setting_a, context, budget=30)):
        setting_a.check(plan, context)
        # a human always beats the onboard detector on a hard task (P_hc >= 1/2 > P_rc)
        assert plan.assignments[0].detect == "H1"


def test_the_python_api_reaches_both(setting_a, contexts):
    context = contexts[0]
    assert ae.baseline("greedy", context, scenario=setting_a) == greedy(setting_a, context)
    assert ae.baseline("local_search", context, scenario=setting_a, seed=2, budget=50) == \
        local_search(setting_a, context, seed=2, budget=50)


def aehrl_command() -> str:
    """The ``aehrl`` script of the interpreter running the tests (the project's virtualenv)."""
    beside = Path(sys.executable).with_name("aehrl")
    return str(beside) if beside.exists() else (shutil.which("aehrl") or "aehrl")


def test_the_command_line_writes_a_local_search_plan(setting_a, contexts, tmp_path):
    context_file = tmp_path / "context.json"
    context_file.write_text(json.dumps(contexts[0].model_dump(mode="json")))
    out = tmp_path / "plan.json"
    proc = subprocess.run([aehrl_command(), "baseline", "local_search", str(context_file), "--budget", "300",
                           "--out", str(out)], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    plan, _ = ae.load_plan(out, contexts[0], scenario=setting_a)
    assert plan == local_search(setting_a, contexts[0], seed=0, budget=300)
