"""The two paths of the intra-option policy compute one distribution (docs/model.md §6.4).

Decoding samples POI by POI; PPO's update scores the sampled actions in one teacher-forced pass.
If the two disagreed, the PPO ratio would start away from 1 and the "old" log-probabilities would
belong to a different policy.
"""

from __future__ import annotations

import math

import pytest
import torch

ATOL = 1e-5

NO_LOADS = {
    "name": "AeHRL2-no-loads",
    "options": [
        {"name": "allocate", "fields": ["robot", "nav", "capture"], "encoder": {"type": "cross_attention"},
         "policy": {"type": "gru", "load_features": False}},
        {"name": "detect", "fields": ["detect"], "encoder": {"type": "hca"}, "predecessors": ["allocate"],
         "policy": {"type": "gru", "load_features": False, "logit_clip": 3.0}},
    ],
}


def assert_same_distribution(first, second) -> None:
    assert len(first.logp) == len(second.logp)
    for n, (a, b) in enumerate(zip(first.logp, second.logp)):
        assert torch.allclose(a, b, atol=ATOL, rtol=0), (n, (a - b).abs().max())
    for n, (a, b) in enumerate(zip(first.entropy, second.entropy)):
        assert torch.allclose(a, b, atol=ATOL, rtol=0), (n, (a - b).abs().max())
    assert torch.allclose(first.values, second.values, atol=ATOL, rtol=0)


@pytest.mark.parametrize("hierarchy", ["aehrl4", "aehrl2", "atrl", pytest.param(NO_LOADS, id="no-load-features")])
def test_teacher_forced_scores_match_the_sampling_path(build, batch_a, hierarchy):
    """aehrl2's first option and atrl's only one decode several fields per POI, in order."""
    policy = build(hierarchy)
    with torch.no_grad():
        sampled = policy(batch_a, generator=torch.Generator().manual_seed(3))
        scored = policy(batch_a, sampled.actions)
    for f in sampled.actions:
        assert torch.equal(scored.actions[f], sampled.actions[f])
    assert_same_distribution(sampled, scored)


def test_teacher_forced_scores_match_greedy_decoding(build, batch_a):
    policy = build("aehrl2")
    with torch.no_grad():
        greedy = policy(batch_a, greedy=True)
        scored = policy(batch_a, greedy.actions)
    assert_same_distribution(greedy, scored)
    # greedy takes the most likely candidate, whose probability is at least uniform's 1/n
    counts = batch_a.counts
    for option, lp in zip(policy.config.options, greedy.logp):
        for m, name in enumerate(option.fields):
            field = next(f for f in policy.scenario.decision_fields if f.name == name)
            n = counts[field.candidates] + (1 if field.token else 0)
            assert (lp[..., m] >= -math.log(n) - 1e-6).all(), name


def test_sampling_is_seeded_by_the_generator_only(build, batch_a):
    policy = build("aehrl4")
    with torch.no_grad():
        one = policy(batch_a, generator=torch.Generator().manual_seed(5))
        torch.rand(100)  # the global RNG moves; the plans must not
        two = policy(batch_a, generator=torch.Generator().manual_seed(5))
        other = policy(batch_a, generator=torch.Generator().manual_seed(6))
    assert all(torch.equal(one.actions[f], two.actions[f]) for f in one.actions)
    assert any(not torch.equal(one.actions[f], other.actions[f]) for f in one.actions)


def test_scoring_keeps_gradients_for_ppo(build, batch_a):
    policy = build("atrl")
    with torch.no_grad():
        sampled = policy(batch_a, generator=torch.Generator().manual_seed(3))
    scored = policy(batch_a, sampled.actions)
    scored.logp[0].sum().backward()
    grads = [p.grad for p in policy.parameters() if p.requires_grad]
    assert any(g is not None and g.abs().sum() > 0 for g in grads)


@pytest.mark.parametrize("order", ["context", "time"])
def test_plan_aware_decoders_agree_in_either_walk_order_and_reuse_the_rollouts_plan_state(build, batch_a, order):
    import yaml

    from helpers import ROOT

    data = yaml.safe_load((ROOT / "hierarchies" / "aehrl4.yaml").read_text())
    for option in data["options"]:
        option["policy"] = {"type": "gru", "order": order}
    policy = build(data)
    with torch.no_grad():
        sampled = policy(batch_a, generator=torch.Generator().manual_seed(3))
        scored = policy(batch_a, sampled.actions)
        reused = policy(batch_a, sampled.actions, plans=sampled.plans)
    assert all(p is not None for p in sampled.plans)
    for a, b, c in zip(sampled.logp, scored.logp, reused.logp):
        assert torch.allclose(a, b, atol=1e-5) and torch.allclose(b, c, atol=1e-6)


def test_with_a_deadline_a_humans_next_job_is_timed_by_its_end_against_it():
    from aehrl_core.models.policies.gru import HOUR, teacher_loads

    # one human (after the token) takes both POIs: jobs at 0 s for 50 s and at 100 s for 60 s
    onehot = torch.tensor([[[0.0, 1.0], [0.0, 1.0]]])
    job = (torch.tensor([[0.0, 100.0]]), torch.tensor([[50.0, 60.0]]))
    xy = torch.zeros(1, 2, 2)
    plain = teacher_loads(onehot, xy, False, time=True, job=job, offset=1)
    timed = teacher_loads(onehot, xy, False, time=True, job=job, deadline_s=120.0, offset=1)
    # the first job begins at 0 s; the second at max(100, 50 s busy) = 100 s, so it ends at 160 s
    assert plain[0, :, 1, 3].tolist() == pytest.approx([0.0, 100.0 / HOUR])
    assert timed[0, :, 1, 3].tolist() == pytest.approx([(50.0 - 120.0) / HOUR, (160.0 - 120.0) / HOUR])
    assert torch.equal(plain[..., :3], timed[..., :3]) and (timed[:, :, 0] == 0).all()  # the token: no time


def test_with_a_deadline_decoding_and_teacher_forcing_agree(build):
    import aehrl_core as ae
    from aehrl_core.models.batch import ContextBatch

    timed = ae.load_scenario("setting_a_30min")
    batch = ContextBatch.from_contexts(timed, [timed.context("evaluation", 0, n) for n in range(3)])
    policy = build("aehrl4", scenario=timed)
    with torch.no_grad():
        sampled = policy(batch, generator=torch.Generator().manual_seed(3))
        scored = policy(batch, sampled.actions)
        late = policy(batch, sampled.actions, plans=[None if p is None else _without_deadline(p) for p in sampled.plans])
    assert all(p.deadline_s == 1800.0 for p in sampled.plans)
    assert_same_distribution(sampled, scored)
    assert any((a - b).abs().max() > 1e-4 for a, b in zip(scored.logp[1:], late.logp[1:]))  # the clock reaches them


def _without_deadline(plan):
    import dataclasses

    return dataclasses.replace(plan, deadline_s=None)
