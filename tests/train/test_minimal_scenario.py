"""A second scenario, implementing only the scenario contract (aehrl_core/domain/scenario.py), trains.

The ``minimal`` scenario (tests/data/plugins/minimal) registers through an ``aehrl`` entry point like any
installed plugin; it has no plan-state hook, no upper bound and its own fidelity names, and no improver unless its
file says ``improves: true`` (``minimal_improving.scenario.yaml``).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.domain.scenario import ImproverHook, PlanStateHook, Scenario, UpperBoundHook, improver
from aehrl_core.errors import ArgumentError
from aehrl_core.evaluate.bound import upper_bound
from aehrl_core.planning.decoding import Decoding
from aehrl_core.plugins import default_plugins
from helpers import ROOT, assert_one_line_error, run_cli

MINIMAL = ROOT / "tests" / "data" / "plugins" / "minimal"
PLAIN, IMPROVING = MINIMAL / "minimal.scenario.yaml", MINIMAL / "minimal_improving.scenario.yaml"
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
    for protocol in (Scenario, PlanStateHook, UpperBoundHook, ImproverHook):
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


def _whole(scenario):
    """An untrained whole-plan model (:data:`WHOLE`) of ``scenario``, as ``load_policy`` returns one."""
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.planning.assign import TrainedPolicy

    config = load_hierarchy(WHOLE, plugins=scenario.plugins)
    return TrainedPolicy(build_policy(config, scenario, scenario.plugins, seed=0), scenario, {"model": WHOLE["name"]},
                         "")


def _refused(asked: str, name: str = "minimal_small") -> str:
    """The one line a scenario without the improver is refused with where ``asked`` needs it."""
    return f"^{re.escape(asked)} needs a scenario that improves plans .*; {name} has none$"


def test_the_improver_is_optional_and_the_minimal_scenario_shows_it_both_ways(minimal_plugin):
    plain, improving = ae.load_scenario(PLAIN), ae.load_scenario(IMPROVING)
    assert isinstance(plain, Scenario) and not isinstance(plain, ImproverHook)
    assert isinstance(improving, Scenario) and isinstance(improving, ImproverHook)
    context = improving.context("evaluation", 0, 0)
    compiled = improving.compile(context)
    onboard = {"robot": np.zeros(4, dtype=np.int64), "detect": np.zeros(4, dtype=np.int64)}  # 1 point a task
    better = improving.improve(context, [onboard], seed=0, budget=30)
    assert improving.expected(compiled, better).score > improving.expected(compiled, onboard).score == 4.0
    again = improving.improve(context, [onboard], seed=0, budget=30)
    assert all(np.array_equal(better[f], again[f]) for f in better)  # the same plan for the same seed
    assert improver(improving, "polish") is improving
    with pytest.raises(ArgumentError, match=_refused("polish")):
        improver(plain, "polish")


def test_polish_and_search_are_refused_in_one_line_without_an_improver_and_plan_with_one(minimal_plugin,
                                                                                        one_torch_thread):
    plain, improving = ae.load_scenario(PLAIN), ae.load_scenario(IMPROVING)
    for decoding, asked in ((Decoding(polish=20), "polish"), (Decoding(search=60), "search@CALLS")):
        with pytest.raises(ArgumentError, match=_refused(asked)):
            _whole(plain).assign(plain.context("evaluation", 0, 0), decoding)
        policy, contexts = _whole(improving), [improving.context("evaluation", 0, n) for n in range(3)]
        one_pass = policy.assign_with_trace(contexts).trace
        plans, trace = policy.assign_with_trace(contexts, decoding, seed=1)
        for context, plan, before in zip(contexts, plans, one_pass):
            assert improving.simulate(context, plan).expected >= before.score
        if decoding.search:  # the walk ran out of changes that score more: the improver had the rest
            assert any(t.annealed for t in trace)


def test_a_teacher_from_the_policys_plans_is_refused_in_one_line_without_an_improver(minimal_plugin, tmp_path,
                                                                                     one_torch_thread):
    from aehrl_core.config.hierarchy import load_hierarchy

    polish = {**TINY, "imitation.iterations": 1, "imitation.budget": 8, "imitation.steps": 1,
              "imitation.minibatch": 2, "imitation.polish_from": 0, "imitation.polish_samples": 2}
    hierarchy = MINIMAL / "minimal.hierarchy.yaml"
    with pytest.raises(ArgumentError, match=_refused("imitation.polish_from (a teacher that starts from the "
                                                     "policy's plans)")):
        ae.train_model(hierarchy, PLAIN, iterations=1, out=tmp_path / "plain", tracking=False, overrides=polish,
                       progress=False)
    assert not (tmp_path / "plain").exists()
    run = ae.train_model(load_hierarchy(hierarchy), IMPROVING, iterations=1, out=tmp_path / "improving",
                         tracking=False, overrides=polish, progress=False)
    row = json.loads((run.out / "metrics.jsonl").read_text().splitlines()[0])
    assert row["imitation/teacher_score_mean"] >= row["imitation/start_score_mean"] - 1e-9


def test_the_command_line_refuses_polish_search_and_a_teacher_from_a_start_without_an_improver(
        minimal_plugin, tmp_path, one_torch_thread):
    from aehrl_core.config.hierarchy import load_hierarchy

    plain = ae.load_scenario(PLAIN)
    run = ae.train_model(load_hierarchy(WHOLE, plugins=plain.plugins), plain, iterations=1, out=tmp_path / "run",
                         tracking=False, overrides={**TINY, "imitation.iterations": 0}, progress=False).out
    context = tmp_path / "context.json"
    context.write_text(plain.context("evaluation", 0, 0).model_dump_json())
    for flag, asked in (("--polish", "polish"), ("--search", "search@CALLS")):
        proc = run_cli("assign", run, context, flag, "20", "--out", tmp_path / "plan.json")
        assert_one_line_error(proc, f"{asked} needs a scenario that improves plans", "minimal_small has none")
        assert not (tmp_path / "plan.json").exists()
        proc = run_cli("assign", run, context, flag, "20", "--scenario", IMPROVING, "--out", tmp_path / "plan.json")
        assert proc.returncode == 0 and (tmp_path / "plan.json").is_file(), proc.stderr
        (tmp_path / "plan.json").unlink()
    proc = run_cli("train", MINIMAL / "minimal.hierarchy.yaml", "--scenario", PLAIN, "--iterations", "1", "--quiet",
                   "--no-tracking", "--out", tmp_path / "teacher", *[a for kv in (
                       "imitation.iterations=1", "imitation.polish_from=0", "workers=0") for a in ("--set", kv)])
    assert_one_line_error(proc, "imitation.polish_from (a teacher that starts from the policy's plans) needs a "
                                "scenario that improves plans", "minimal_small has none")
    assert not (tmp_path / "teacher").exists()
