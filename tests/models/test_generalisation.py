"""One network serves any team size, and ids are labels, not features (docs/model.md §6.1, §6.4).

The candidates of every field are scored as tokens against the GRU state, so a policy built for
setting a (5 humans, 7 robots, 50 POIs) decodes setting c (20, 24, 200) unchanged; the scenario
object given at build time only provides feature widths (the same in every setting) and
``plan_from_indices``.
"""

from __future__ import annotations

import math

import pytest
import torch

import aehrl_core as ae
from aehrl_core.domain.context import Context
from aehrl_core.models.batch import ContextBatch


def assert_complete_plan(plan, context, scenario) -> None:
    """Every task assigned exactly once, every id one the context knows, and it simulates."""
    humans, robots = {h.id for h in context.humans}, {r.id for r in context.robots}
    tasks = [a.task for a in plan.assignments]
    assert sorted(tasks) == sorted(t.id for t in context.tasks)
    for a in plan.assignments:
        assert a.robot in robots
        assert a.nav in humans | {"auto"} and a.capture in humans | {"auto"}
        assert a.detect in humans | {"onboard"}
    scenario.check(plan, context)  # the project's own plan check: raises PlanError on any of the above
    result = ae.simulate(context, plan, scenario=scenario)
    assert math.isfinite(result.expected) and abs(result.normalised) <= 1.0
    assert set(result.tasks) == set(tasks)


@pytest.mark.parametrize("setting", ["setting_a", "setting_c"])
def test_a_network_built_for_setting_a_plans_setting_a_and_c(build, setting_a, setting_c, setting):
    scenario = {"setting_a": setting_a, "setting_c": setting_c}[setting]
    policy = build("aehrl4")  # built with the setting-a scenario
    contexts = [scenario.context("evaluation", 0, n) for n in range(2)]
    batch = ContextBatch.from_contexts(scenario, contexts)
    k, i, j = contexts[0].sizes()
    with torch.no_grad():
        greedy = policy(batch, greedy=True)
        sampled = policy(batch, generator=torch.Generator().manual_seed(0))
    for out in (greedy, sampled):
        assert {f: tuple(a.shape) for f, a in out.actions.items()} == {f: (2, j) for f in out.actions}
        for ctx, plan in zip(contexts, policy.plans(contexts, out.actions)):
            assert_complete_plan(plan, ctx, scenario)
    # the pointer heads really range over this team, not over setting a's 7 robots and 5 humans
    assert int(sampled.actions["detect"].max()) <= k and int(sampled.actions["robot"].max()) < i
    if setting == "setting_c":
        assert len(sampled.actions["robot"].unique()) > 7 and int(sampled.actions["nav"].max()) > 5


def renamed(context: Context) -> tuple[Context, dict[str, str]]:
    """The same context with every human, robot and task given a new id (same order)."""
    data = context.model_dump(mode="python")
    mapping = {}
    for kind, prefix in (("humans", "operator-"), ("robots", "unit_"), ("tasks", "poi.")):
        for n, entity in enumerate(data[kind]):
            new = f"{prefix}{len(data[kind]) - n:03d}"  # nothing in common with the old ids, not even order
            mapping[entity["id"]] = new
            entity["id"] = new
    return ae.load_context(data), mapping


def test_renaming_every_entity_gives_the_same_plan_up_to_the_renaming(build, setting_a, contexts_a):
    policy = build("aehrl4")
    pairs = [renamed(c) for c in contexts_a]
    others = [p[0] for p in pairs]
    with torch.no_grad():
        before = policy(ContextBatch.from_contexts(setting_a, contexts_a), greedy=True)
        after = policy(ContextBatch.from_contexts(setting_a, others), greedy=True)
    for f in before.actions:
        assert torch.equal(before.actions[f], after.actions[f])
    for old_ctx, (new_ctx, mapping), old, new in zip(contexts_a, pairs, policy.plans(contexts_a, before.actions),
                                                     policy.plans(others, after.actions)):
        assert {h.id for h in new_ctx.humans}.isdisjoint(h.id for h in old_ctx.humans)
        keep = {"auto": "auto", "onboard": "onboard"}
        translated = [{k: {**mapping, **keep}[v] for k, v in a.model_dump().items()} for a in old.assignments]
        assert translated == [a.model_dump() for a in new.assignments]
        assert ae.simulate(old_ctx, old, scenario=setting_a).expected == pytest.approx(
            ae.simulate(new_ctx, new, scenario=setting_a).expected, abs=1e-9)

