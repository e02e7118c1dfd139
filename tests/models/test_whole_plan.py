"""Whole-plan options (docs/model.md §6.7): a reference plan above the first option, the non-autoregressive policy,
passes. The untrained model plans what its reference plans; sampling and scoring given actions compute one
distribution; several plans per context share one encoding without changing it; passes never lose the best
plan so far, and a reference model never returns a plan worse than its reference's, saying where it did not return
its own.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aehrl_core.errors import ArgumentError
from aehrl_core.planning.decoding import Decoding
from helpers import WP_SMALL, assert_one_line_error, run_cli

ATOL = 1e-5

#: a four-option whole-plan hierarchy: each option sees the reference and the option above
WP_FOUR = {"name": "WP4-small", "reference": "greedy", "embedding": {"type": "linear", "d": 16},
           "options": [{"name": f, "fields": [f], "encoder": {"type": "hca", "heads": 2},
                        "predecessors": [p] if p else [], "policy": {"type": "nar"}}
                       for f, p in (("robot", None), ("nav", "robot"), ("capture", "nav"), ("detect", "capture"))]}


@pytest.fixture(scope="module")
def ref_batch(build, contexts_a):
    policy = build(WP_SMALL)
    return policy, policy.batch(contexts_a)


def test_the_untrained_model_plans_what_its_reference_plans(ref_batch, setting_a, contexts_a, plugins):
    policy, batch = ref_batch
    with torch.no_grad():
        out = policy(batch, greedy=True)
    greedy = plugins.baselines.get("greedy")
    for n, context in enumerate(contexts_a):
        want = setting_a.check(greedy(setting_a, context), context).choice
        for field, values in want.items():
            assert out.actions[field][n].tolist() == list(values), field
            assert batch.reference[field][n].tolist() == list(values), field
    assert set(batch.outcome) == {"humans", "robots", "tasks"}


@pytest.mark.parametrize("hierarchy", [WP_SMALL, WP_FOUR], ids=["one-option", "four-options"])
def test_sampling_and_scoring_given_actions_are_one_distribution(build, contexts_a, hierarchy):
    policy = build(hierarchy)
    batch = policy.batch(contexts_a)
    with torch.no_grad():
        rolled = policy(batch, repeat=4, generator=torch.Generator().manual_seed(3))
        scored = policy(batch.repeat(4), rolled.actions)
    for a, b in zip(rolled.logp, scored.logp):
        assert torch.allclose(a, b, atol=ATOL, rtol=0)
    for a, b in zip(rolled.entropy, scored.entropy):
        assert torch.allclose(a, b, atol=ATOL, rtol=0)
    changed = sum(int((rolled.actions[f] != batch.repeat(4).reference[f]).sum()) for f in rolled.actions)
    assert changed > 0  # sampling explores away from the reference


@pytest.mark.parametrize("hierarchy", ["aehrl4", WP_SMALL, WP_FOUR], ids=["aehrl4", "nar", "nar-four-options"])
def test_several_plans_per_context_share_one_encoding_without_changing_it(build, contexts_a, hierarchy):
    """``repeat`` encodes each context once where an option sees no earlier decision: the same scores as the
    repeated batch, gradients included. AeHRL4's first option shares its encoding and the others do not; ``nar``
    (``shares_repeats``) also computes each context's distribution once and gets the per-context reference."""
    policy = build(hierarchy)
    batch = policy.batch(contexts_a)
    with torch.no_grad():
        rolled = policy(batch.repeat(3), generator=torch.Generator().manual_seed(0))
    shared = policy(batch, rolled.actions, repeat=3)
    plain = policy(batch.repeat(3), rolled.actions)
    for a, b in zip(shared.entropy, plain.entropy):
        assert torch.allclose(a, b, atol=ATOL, rtol=0)
    for a, b in zip(shared.logp, plain.logp):
        assert torch.allclose(a, b, atol=ATOL, rtol=0)
    assert torch.allclose(shared.values, plain.values, atol=ATOL, rtol=0)
    grads = []
    for out in (shared, plain):
        policy.zero_grad()
        sum(lp.sum() for lp in out.logp).backward()
        grads.append(torch.cat([p.grad.flatten() for p in policy.parameters() if p.grad is not None]))
    assert torch.allclose(grads[0], grads[1], atol=1e-4, rtol=1e-4)


def test_a_reference_model_refuses_a_batch_without_its_reference(ref_batch, batch_a):
    policy, _ = ref_batch
    with pytest.raises(ValueError, match="plans against a reference plan"):
        policy(batch_a, greedy=True)


def test_map_forward_inverts_map_back(setting_a, contexts_a):
    from aehrl_core.planning.assign import map_back, map_forward, transforms

    context = contexts_a[0]
    rng = np.random.default_rng(0)
    choice = {f.name: rng.integers(0, len(getattr(context, f.candidates)) + f.offset, len(context.tasks))
              for f in setting_a.decision_fields}
    for t in transforms(context, 10, seed=4):
        there = map_forward(setting_a, choice, t)
        back = map_back(setting_a, there, t)
        for f in choice:
            np.testing.assert_array_equal(back[f], choice[f])


@pytest.fixture(scope="module")
def trained_small(build, setting_a, tmp_path_factory):
    """WP1-small as a loadable policy (seeded init: its plans are its reference's, bias on the reference)."""
    from aehrl_core.planning.assign import TrainedPolicy

    policy = build(WP_SMALL)
    return TrainedPolicy(policy, setting_a, {"model": "WP1-small"}, "memory")


def test_passes_keep_the_best_plan_so_far_and_never_return_less_than_the_reference(trained_small, setting_a,
                                                                                    contexts_a):
    # an untrained bias of 3 copies the reference; weaken it so that passes have something to choose
    with torch.no_grad():
        for b in trained_small.policy.options[0].policy.bias.values():
            b.fill_(0.5)
    plans, trace = trained_small.assign_with_trace(contexts_a, Decoding(passes=3, samples=4), seed=1)
    for n, (context, plan) in enumerate(zip(contexts_a, plans)):
        after = list(trace[n].passes)
        assert after == sorted(after) and len(after) == 3  # the best so far never drops
        assert trace[n].decoded.score == after[-1]
        assert setting_a.simulate(context, plan).expected == pytest.approx(max(after[-1], trace[n].reference),
                                                                          abs=1e-9)
    one, trace = trained_small.assign_with_trace(contexts_a)  # one greedy pass
    for n, context in enumerate(contexts_a):
        result = setting_a.simulate(context, one[n])
        assert result.expected == pytest.approx(max(trace[n].decoded.score, trace[n].reference), abs=1e-9)
        assert trace[n].fallback == (trace[n].reference > trace[n].decoded.score)
        assert trace[n].score == pytest.approx(result.expected, abs=1e-9)


def _worse_than_the_reference(trained, monkeypatch, context):
    """Make every plan ``trained`` decodes the random baseline's, which scores less than its reference (greedy's);
    returns that plan's index arrays and the reference."""
    from aehrl_core.models.reference import reference_for

    scenario = trained.scenario
    compiled = scenario.compile(context)
    reference = reference_for(scenario, context, trained.policy.config.reference, compiled)
    random = scenario.plugins.baselines.get("random")(scenario, context, seed=0)
    worse = {f: np.asarray(a) for f, a in scenario.check(random, context).choice.items()}
    assert scenario.expected(compiled, worse).score < reference.score
    monkeypatch.setattr(trained, "_candidates", lambda batch, samples, generator: [[worse]] * batch.size)
    return worse, reference


def test_where_the_reference_scores_more_its_plan_is_returned_and_the_trace_says_so(trained_small, setting_a,
                                                                                    contexts_a, monkeypatch):
    context = contexts_a[0]
    worse, reference = _worse_than_the_reference(trained_small, monkeypatch, context)
    (plan,), (trace,) = trained_small.assign_with_trace([context])
    assert trace.fallback and trace.reference == reference.score
    assert trace.decoded.score == setting_a.expected(setting_a.compile(context), worse).score < trace.reference
    assert {f: list(a) for f, a in setting_a.check(plan, context).choice.items()} == \
        {f: list(a) for f, a in reference.choice.items()}  # the reference's plan, not the model's
    assert setting_a.simulate(context, plan).expected == pytest.approx(reference.score, abs=1e-9)


def test_aehrl_assign_says_where_it_wrote_the_references_plan(trained_small, setting_a, contexts_a, monkeypatch,
                                                             tmp_path):
    from aehrl_core.cli import learn

    context = contexts_a[0]
    _, reference = _worse_than_the_reference(trained_small, monkeypatch, context)
    monkeypatch.setattr(learn.ae, "load_policy", lambda *a, **k: trained_small)
    path = tmp_path / "c.context.json"
    path.write_text(context.model_dump_json(), encoding="utf-8")
    done = run_cli("assign", "memory", path, "--out", tmp_path / "plan.json")
    assert done.returncode == 0, done.stderr
    line = done.stderr.strip()
    assert "\n" not in line and line.startswith(f"greedy (reference): {reference.score:.1f}; pass 1: ")
    assert line.endswith("the plan written is greedy's")
    assert_one_line_error(run_cli("assign", "memory", path, "--best"), "--best is always on now")


def test_an_evaluation_reports_the_one_pass_before_the_fallback(trained_small, setting_a, monkeypatch):
    from aehrl_core.evaluate import rows
    from aehrl_core.evaluate.contenders import Contender
    from aehrl_core.evaluate.report import summarise

    import aehrl_core.planning.assign as assign_module

    monkeypatch.setattr(assign_module, "load_policy", lambda *a, **k: trained_small)  # what learned_rows loads
    context = setting_a.context("evaluation", 0, 0)
    _worse_than_the_reference(trained_small, monkeypatch, context)
    contender = Contender("WP1-small", "learned", "memory")
    (n, row), = rows.learned_rows(contender, setting_a, 0, [0])
    assert n == 0 and row["fallback"] == 1.0 and row["decoded"] < row["expected"]
    per_context = {m: [row[m]] * 2 for m in row}
    summary = summarise(per_context)
    assert summary["fallback_share"] == 1.0 and summary["decoded_aps"] < summary["aps"]


def test_each_pass_decodes_against_the_best_plan_of_the_pass_before(build, setting_a, contexts_a, monkeypatch):
    """Pass 1 decodes against greedy's plan, pass 2 against pass 1's best plan (what ``passes=1`` returns where it
    does not fall back to greedy's, which the next pass never reads)."""
    from aehrl_core.planning.assign import TrainedPolicy

    trained = TrainedPolicy(build(WP_SMALL), setting_a, {"model": "WP1-small"}, "memory")
    with torch.no_grad():  # no bonus on the reference's choice: pass 1's plans are not greedy's
        for b in trained.policy.options[0].policy.bias.values():
            b.fill_(0.0)
    first, trace = trained.assign_with_trace(contexts_a, Decoding(passes=1, samples=4), seed=1)
    seen = []  # the reference plan of every batch the policy decodes, per field (contexts, j)
    forward = trained.policy.forward
    monkeypatch.setattr(trained.policy, "forward",
                        lambda batch, *a, **kw: seen.append({f: t.tolist() for f, t in batch.reference.items()})
                        or forward(batch, *a, **kw))
    trained.assign_many(contexts_a, Decoding(passes=2, samples=4), seed=1)
    def lists(plan, context):
        return {f: list(map(int, a)) for f, a in setting_a.check(plan, context).choice.items()}

    greedy = [lists(setting_a.plugins.baselines.get("greedy")(setting_a, c), c) for c in contexts_a]
    best_of_one = [lists(plan, c) for plan, c in zip(first, contexts_a)]
    assert len(seen) == 2  # one forward pass per pass: greedy and sampled plans together
    assert [{f: seen[0][f][n] for f in seen[0]} for n in range(len(contexts_a))] == greedy
    second = [{f: seen[1][f][n] for f in seen[1]} for n in range(len(contexts_a))]
    for n, context in enumerate(contexts_a):  # pass 1's own best plan, whether or not passes=1 returns it
        assert setting_a.expected(setting_a.compile(context), second[n]).score == trace[n].decoded.score
        if not trace[n].fallback:
            assert second[n] == best_of_one[n]
    assert second != greedy  # pass 1 changed something, so the two references differ


def test_passes_need_a_reference(build, setting_a, contexts_a):
    from aehrl_core.planning.assign import TrainedPolicy

    plain = TrainedPolicy(build("atrl"), setting_a, {"model": "AtRL"}, "memory")
    with pytest.raises(ArgumentError, match="no reference plan"):
        plain.assign_many(contexts_a[:1], Decoding(passes=2))
    (plan,), trace = plain.assign_with_trace(contexts_a[:1])
    assert trace is None  # no reference, nothing to fall back to


def test_contender_names_carry_passes_and_an_old_best_is_told_it_is_always_on():
    from aehrl_core.planning.decoding import ContenderName

    assert ContenderName.parse("runs/wp1+passes4+samples16") == ContenderName("runs/wp1", Decoding(samples=16,
                                                                                                   passes=4))
    for bad, what in (("runs/wp1+passes0", "at least 1"), ("runs/wp1+passes2+passes2", "given twice"),
                      ("runs/wp1+bests", "unknown setting"), ("runs/wp1+best", "'\\+best' is always on now")):
        with pytest.raises(ArgumentError, match=what) as info:
            ContenderName.parse(bad)
        assert "\n" not in str(info.value)
