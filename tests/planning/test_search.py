"""aehrl_core/planning/search.py: the policy's proposal ranks single changes, the walk keeps what scores more, and the search
is never worse than the plan it starts from."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aehrl_core.planning.decoding import Decoding
from aehrl_core.planning.search import guided, ranked_moves, search, walk

FIELDS = ["a", "b"]


def test_moves_are_ranked_by_margin_layer_by_layer_and_never_the_plans_own_choice():
    proposal = {"a": np.array([[0.0, 1.0, -1.0], [-2.0, 0.0, -0.5]]), "b": np.array([[0.0, 3.0], [-1.0, 0.0]])}
    choice = {"a": np.array([0, 1]), "b": np.array([0, 1])}
    # layer 0: each (POI, field)'s best change; layer 1: the second best
    assert ranked_moves(proposal, choice, FIELDS) == [("b", 0, 1), ("a", 0, 1), ("a", 1, 2), ("b", 1, 0),
                                                       ("a", 0, 2), ("a", 1, 0)]


def _target_score(target):
    """A plan's score: how many of its entries equal ``target``'s (the best plan is the target)."""
    return lambda choice: float(sum(int((choice[f] == target[f]).sum()) for f in FIELDS))


def test_the_walk_keeps_only_what_scores_more_and_spends_at_most_its_calls():
    target = {"a": np.array([2, 0, 1]), "b": np.array([1, 1, 0])}
    start = {"a": np.array([0, 0, 0]), "b": np.array([0, 0, 0])}
    score = _target_score(target)
    calls = []

    def counted(choice):
        calls.append(1)
        return score(choice)

    def order(choice):  # a policy that knows the target: its changes rank first
        margins = {f: np.where(np.arange(n)[None, :] == target[f][:, None], 1.0, -1.0) for f, n in (("a", 3), ("b", 2))}
        return ranked_moves(margins, choice, FIELDS)

    best, value, trace = walk(counted, order, start, score(start), 50, refresh=2)
    assert value == 6.0 and all((best[f] == target[f]).all() for f in FIELDS)
    assert len(calls) == trace.walked <= 50 and trace.kept == 4
    assert trace.after_proposal == sorted(trace.after_proposal)  # never worse after a proposal

    few, value, trace = walk(counted, order, start, score(start), 2)
    assert trace.walked == 2 and value == score(start) + 2
    assert all((start[f] == 0).all() for f in FIELDS)  # the start is not changed in place


@pytest.mark.slow(seconds=4)
def test_the_guided_search_plans_from_the_policys_reading_and_is_never_worse_than_its_start(setting_a,
                                                                                          one_torch_thread):
    from aehrl_core.config.hierarchy import hierarchy_path, load_hierarchy
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.models.reference import reference_for

    plugins = setting_a.plugins
    policy = build_policy(load_hierarchy(hierarchy_path("wp1"), plugins=plugins), setting_a, plugins, seed=0).eval()
    context = setting_a.context("evaluation", 0, 0)
    batch = policy.batch([context])
    with torch.no_grad():
        proposal = policy.proposals(batch)
        decoded = policy(batch, greedy=True).actions
    for name, margins in proposal.items():  # the proposal's argmax is the one-pass plan; 0 on the reference
        assert torch.equal(margins.argmax(-1), decoded[name])
        assert torch.all(margins.gather(-1, batch.reference[name].unsqueeze(-1)) == 0)

    compiled = setting_a.compile(context)
    reference = reference_for(setting_a, context, "greedy", compiled)
    for finish in (setting_a, None):  # finished by the scenario's improver, or the walk's plan as it ended
        choice, trace = guided(policy, setting_a, context, 60, finish=finish, seed=1)
        assert setting_a.expected(compiled, choice).score >= trace.start >= reference.score
        assert trace.walked + trace.annealed + 1 <= 60 and (finish is not None or trace.annealed == 0)


def test_the_search_walks_any_order_from_any_start_and_its_improver_has_what_the_walk_leaves(setting_a):
    context = setting_a.context("evaluation", 0, 0)
    compiled = setting_a.compile(context)
    start = {f: np.asarray(a) for f, a in setting_a.check(setting_a.plugins.baselines.get("greedy")(
        setting_a, context), context).choice.items()}
    score = setting_a.expected(compiled, start).score
    nothing = []  # an order with no change to try: the walk ends at once, the improver has every call
    choice, trace = search(setting_a, context, compiled, start, score, 30, lambda choice: nothing, setting_a, seed=2)
    assert (trace.walked, trace.annealed) == (0, 30) and setting_a.expected(compiled, choice).score >= score
    again = setting_a.improve(context, [start], seed=2, budget=30)
    assert all(np.array_equal(choice[f], again[f]) for f in choice)
    choice, trace = search(setting_a, context, compiled, start, score, 30, lambda choice: nothing, None, seed=2)
    assert trace.annealed == 0 and all(np.array_equal(choice[f], start[f]) for f in start)


def test_search_is_a_contender_of_its_own():
    from aehrl_core.errors import ArgumentError
    from aehrl_core.planning.decoding import ContenderName

    assert ContenderName.parse("runs/wp1-setting_a-s0+search@200").decoding.search == 200
    assert ContenderName.parse("runs/wp1-setting_a-s0").decoding.search == 0
    for bad, why in (("r+search@0", "at least 1"), ("r+search@200+samples4", "on its own"),
                     ("r+search200", "unknown setting '\\+search200'"), ("r+search@20+search@30", "given twice")):
        with pytest.raises(ArgumentError, match=why):
            ContenderName.parse(bad)


@pytest.mark.slow(seconds=3)
def test_assign_plans_with_the_search_and_refuses_it_for_a_model_that_does_not_propose(setting_a, one_torch_thread):
    from aehrl_core.planning.assign import TrainedPolicy
    from aehrl_core.config.hierarchy import hierarchy_path, load_hierarchy
    from aehrl_core.errors import ArgumentError
    from aehrl_core.models.hierarchy import build_policy

    plugins = setting_a.plugins
    wp1 = build_policy(load_hierarchy(hierarchy_path("wp1"), plugins=plugins), setting_a, plugins, seed=0)
    trained = TrainedPolicy(wp1, setting_a, {"model": "WP1"}, "")
    context = setting_a.context("evaluation", 0, 1)
    (plan,), trace = trained.assign_with_trace([context], Decoding(search=40), seed=2)
    assert setting_a.simulate(context, plan).expected >= max([trace[0].start, *trace[0].after_proposal]) - 1e-9
    assert trained.assign(context, Decoding(search=40), seed=2).model_dump() == plan.model_dump()  # deterministic
    with pytest.raises(ArgumentError, match="on its own"):
        trained.assign(context, Decoding(search=40, samples=4))
    gru = build_policy(load_hierarchy(hierarchy_path("aehrl2"), plugins=plugins), setting_a, plugins, seed=0)
    with pytest.raises(ArgumentError, match="does not propose"):
        TrainedPolicy(gru, setting_a, {"model": "AeHRL2"}, "").assign(context, Decoding(search=40))
