"""AeHRL4 and its ablation AtHRL4 differ only by what upper decisions reach (docs/model.md §6.2, §6.4, §6.6).

Same hierarchy, same embeddings, same attention, same decoders: AtHRL4's weights fit AeHRL4 except
for what reads ``A_pre`` (each HCA block's ``W_Ve``, its share of the output projection ``proj_e``,
its Key part ``W_Ke``, and the option's :class:`ActionEmbedding` with its plan-state Linears). With
decoders that read no plan-state (``time_loads: false``, ``order: context``) and ``W_Ve = W_Ke = 0`` AeHRL4 computes
exactly what AtHRL4 computes; otherwise upper decisions change what lower options see.
"""

from __future__ import annotations

import pytest
import torch

ATTRS = ("humans", "robots", "tasks")
#: option n of AeHRL4 (n = 1, 2, 3) embeds the decisions of option n - 1, whose field is this
PREDECESSOR_FIELD = {1: "robot", 2: "nav", 3: "capture"}


def a_pre_keys() -> set[str]:
    """The parameters AeHRL4 has and AtHRL4 lacks (option 0 is plain cross-attention in both)."""
    keys = set()
    for n, field in PREDECESSOR_FIELD.items():
        keys |= {f"options.{n}.encoder.blocks.{a}.{p}.weight" for a in ATTRS for p in ("w_ve", "proj_e", "w_ke")}
        keys |= {f"options.{n}.action.linear.{field}.{p}" for p in ("weight", "bias")}
        keys |= {f"options.{n}.action.plan.{a}.weight" for a in ATTRS}
        if field != "robot":  # nav and capture have the learned 'auto' token, robot has none
            keys.add(f"options.{n}.action.tokens.tokens.{field}")
    return keys


def without_time_loads(name: str) -> dict:
    """A zoo hierarchy whose decoders read no plan-state (no time loads, context order): only A_pre tells the
    two models apart."""
    import yaml

    from helpers import ROOT

    data = yaml.safe_load((ROOT / "hierarchies" / f"{name}.yaml").read_text())
    for option in data["options"]:
        option["policy"] = {"type": "gru", "time_loads": False, "order": "context"}
    return data


@pytest.fixture(scope="module")
def pair(build):
    """``(aehrl4, athrl4, load result)``: AeHRL4 carrying AtHRL4's weights where the keys match."""
    athrl = build(without_time_loads("athrl4"), seed=1)
    aehrl = build(without_time_loads("aehrl4"), seed=2)
    result = aehrl.load_state_dict(athrl.state_dict(), strict=False)
    return aehrl, athrl, result


def run_all(policy, batch):
    with torch.no_grad():
        greedy = policy(batch, greedy=True)
        sampled = policy(batch, generator=torch.Generator().manual_seed(7))
        scored = policy(batch, sampled.actions)
    return greedy, sampled, scored


def test_athrl4_weights_fit_aehrl4_except_what_reads_a_pre(pair):
    aehrl, athrl, result = pair
    assert result.unexpected_keys == []
    assert set(result.missing_keys) == a_pre_keys()
    assert set(athrl.state_dict()) == set(aehrl.state_dict()) - a_pre_keys()


def test_with_w_ve_and_w_ke_zero_aehrl4_computes_what_athrl4_computes(pair, batch_a):
    aehrl, athrl, _ = pair
    keep = {n: m.weight.detach().clone() for n, m in aehrl.named_modules() if n.endswith((".w_ve", ".w_ke"))}
    assert len(keep) == 18  # three HCA options x three target attributes x (Value, Key)
    try:
        with torch.no_grad():
            for n, m in aehrl.named_modules():
                if n in keep:
                    m.weight.zero_()
        for mine, theirs in zip(run_all(aehrl, batch_a), run_all(athrl, batch_a)):
            for f in theirs.actions:
                assert torch.equal(mine.actions[f], theirs.actions[f]), f
            for a, b in zip(mine.logp + mine.entropy, theirs.logp + theirs.entropy):
                assert torch.allclose(a, b, atol=1e-6, rtol=0)
            assert torch.allclose(mine.values, theirs.values, atol=1e-6, rtol=0)
    finally:
        with torch.no_grad():
            for n, m in aehrl.named_modules():
                if n in keep:
                    m.weight.copy_(keep[n])


def test_with_w_ve_nonzero_upper_decisions_change_the_lower_options(pair, batch_a):
    aehrl, athrl, _ = pair
    assert all(m.weight.abs().sum() > 0 for n, m in aehrl.named_modules() if n.endswith(".w_ve"))
    with torch.no_grad():
        theirs = athrl(batch_a, generator=torch.Generator().manual_seed(7))
        mine = aehrl(batch_a, theirs.actions)  # score AtHRL4's decisions: a like-for-like comparison
    # the first option has no predecessors, so it agrees; every option below it sees A_pre and differs
    assert torch.allclose(mine.logp[0], theirs.logp[0], atol=1e-6, rtol=0)
    assert torch.allclose(mine.values[:, 0], theirs.values[:, 0], atol=1e-6, rtol=0)
    for n in (1, 2, 3):
        assert (mine.logp[n] - theirs.logp[n]).abs().max() > 1e-4, n
        assert (mine.values[:, n] - theirs.values[:, n]).abs().max() > 1e-6, n


# --------------------------------------------------------------------------- plan_state: false


def plan_keys() -> set[str]:
    """The plan-state Linears of AeHRL4's lower options: what ``plan_state: false`` removes."""
    return {f"options.{n}.action.plan.{a}.weight" for n in PREDECESSOR_FIELD for a in ATTRS}


def test_without_plan_state_only_the_plan_linears_go_and_zeroed_they_change_nothing(build, batch_a):
    blind = build({**without_time_loads("aehrl4"), "plan_state": False}, seed=3)
    full = build(without_time_loads("aehrl4"), seed=4)
    result = full.load_state_dict(blind.state_dict(), strict=False)
    assert (result.unexpected_keys, set(result.missing_keys)) == ([], plan_keys())
    with torch.no_grad():
        theirs = blind(batch_a, generator=torch.Generator().manual_seed(7))
        mine = full(batch_a, theirs.actions)
        for n in (1, 2, 3):  # the plan-state reaches every lower option, through A_pre only
            assert (mine.logp[n] - blind(batch_a, theirs.actions).logp[n]).abs().max() > 1e-4, n
        for n, m in full.named_modules():
            if f"{n}.weight" in plan_keys():
                m.weight.zero_()
        mine, again = full(batch_a, theirs.actions), blind(batch_a, theirs.actions)
    for a, b in zip(mine.logp, again.logp):
        assert torch.allclose(a, b, atol=1e-6, rtol=0)


def test_without_plan_state_every_decoder_gets_the_blind_estimates(build, batch_a):
    with torch.no_grad():
        out = build({**without_time_loads("aehrl4"), "plan_state": False}, seed=3)(batch_a, greedy=True)
        full = build(without_time_loads("aehrl4"), seed=3)(batch_a, greedy=True)
    assert all(p is out.plans[0] for p in out.plans)  # the context-only plan-state of the first option
    assert full.plans[1] is not full.plans[0]  # with it, the lower options' plan-states follow the decisions
