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
