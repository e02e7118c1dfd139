"""A second scenario, implementing only the scenario contract (aehrl_core/domain/scenario.py), trains.

The ``minimal`` scenario (tests/data/plugins/minimal) registers through an ``aehrl`` entry point like any
installed plugin; it has no plan-state hook, no upper bound and its own fidelity names.
"""

from __future__ import annotations

import json

import pytest

import aehrl_core as ae
from aehrl_core.domain.scenario import PlanStateHook, Scenario, UpperBoundHook
from aehrl_core.errors import ArgumentError
from aehrl_core.evaluate.bound import upper_bound
from aehrl_core.planning.decoding import Decoding
from aehrl_core.plugins import default_plugins
from helpers import ROOT

MINIMAL = ROOT / "tests" / "data" / "plugins" / "minimal"
TINY = {"batch_contexts": 2, "samples_per_context": 2, "minibatch": 4, "epochs": 1, "validation_contexts": 2,
        "validate_every": 1, "workers": 0, "threads": 1}


@pytest.fixture
def minimal_plugin(monkeypatch):
    """The minimal plugin's folder on ``sys.path``, and a plugin manager that has loaded its entry point."""
    monkeypatch.syspath_prepend(str(MINIMAL))
    default_plugins.cache_clear()
    yield
    monkeypatch.undo()
    default_plugins.cache_clear()


def test_minimal_scenario_meets_the_contract_and_only_it(minimal_plugin):
    scenario = ae.load_scenario(MINIMAL / "minimal.scenario.yaml")
    assert isinstance(scenario, Scenario)
    assert not isinstance(scenario, PlanStateHook) and not isinstance(scenario, UpperBoundHook)
    context = scenario.context("evaluation", 0, 0)
    assert upper_bound(scenario, context) is None
    plan = ae.baseline("random", context, scenario=scenario, seed=0)
    assert ae.simulate(context, plan, scenario=scenario, fidelity="count").fidelity == "count"
    with pytest.raises(ArgumentError, match="unknown fidelity 'kinematic' .known: count."):
        ae.simulate(context, plan, scenario=scenario, fidelity="kinematic")


def test_minimal_scenario_trains_for_one_iteration(minimal_plugin, tmp_path, one_torch_thread):
    run = ae.train_model(MINIMAL / "minimal.hierarchy.yaml", MINIMAL / "minimal.scenario.yaml", iterations=1,
                         seed=0, out=tmp_path / "run", tracking=False, overrides=TINY, progress=False)
    assert run.iterations == 1
    rows = [json.loads(line) for line in (run.out / "metrics.jsonl").read_text().splitlines()]
    assert len(rows) == 1 and 0 < rows[0]["val/normalised_mean"] <= 1
    policy = ae.load_policy(run.out)
    context = policy.scenario.context("evaluation", 0, 0)
    assert [a.task for a in policy.assign(context).assignments] == [t.id for t in context.tasks]


def test_every_member_of_the_contract_is_documented_and_surveillance_has_them(setting_a):
    docs = (ROOT / "docs" / "hooks.md").read_text()
    for protocol in (Scenario, PlanStateHook, UpperBoundHook):
        members = [n for n in (*vars(protocol), *protocol.__annotations__) if not n.startswith("_")]
        assert members
        for name in members:
            assert f"`{name}" in docs, f"{protocol.__name__}.{name} is not documented in docs/hooks.md"
        assert isinstance(setting_a, protocol)


#: a whole-plan hierarchy for the minimal scenario: random's plan as the reference, one nar option
WHOLE = {"name": "MinimalWhole", "scenario": "minimal", "reference": "random", "passes": 2,
         "embedding": {"type": "linear", "d": 8},
         "options": [{"name": "plan", "fields": ["robot", "detect"], "encoder": {"type": "hca", "heads": 1},
                      "policy": {"type": "nar"}}]}


def test_a_reference_without_the_outcome_hook_enters_through_its_decisions_alone(minimal_plugin, tmp_path,
                                                                                  one_torch_thread):
    """The minimal scenario has no ``outcome``: the reference plan's decisions reach A_pre and the policy's bias, no
    outcome rows; the model trains, and assign decodes its passes against random's plan."""
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.domain.scenario import OutcomeHook
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.models.reference import baseline_choice

    scenario = ae.load_scenario(MINIMAL / "minimal.scenario.yaml")
    assert not isinstance(scenario, OutcomeHook)
    config = load_hierarchy(WHOLE, plugins=scenario.plugins)
    policy = build_policy(config, scenario, scenario.plugins, seed=0)
    contexts = [scenario.context("evaluation", 0, n) for n in range(2)]
    batch = policy.batch(contexts)
    assert batch.outcome == {}
    for n, context in enumerate(contexts):
        for field, values in baseline_choice(scenario, context, "random").items():
            assert batch.reference[field][n].tolist() == list(values)
    run = ae.train_model(config, scenario, iterations=1, seed=0, out=tmp_path / "run", tracking=False,
                         overrides={**TINY, "imitation.iterations": 0}, progress=False)
    rows = [json.loads(line) for line in (run.out / "metrics.jsonl").read_text().splitlines()]
    assert 0 <= rows[0]["val/changed_vs_reference"] <= 1 and rows[0]["val/reference_score_mean"] > 0
    plans, trace = ae.load_policy(run.out).assign_with_trace(contexts, Decoding(samples=2))
    assert len(plans) == 2 and all(len(t.passes) == 2 for t in trace)  # the reference's score, then two passes
