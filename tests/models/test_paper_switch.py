"""``paper: true`` gives the paper's network exactly (docs/model.md §8), and the attention can learn to select.

The pinned numbers were produced by the model before the plan-aware extensions existed (commit
fe25066, the same seed, contexts and torch build): under ``paper: true`` every parameter, every
greedy decision and every log-probability is what it was.
"""

from __future__ import annotations

import math

import pytest
import torch

from helpers import ROOT

#: model -> (parameter count, summed greedy log-probability per option, first 10 robot and detect choices
#: of evaluation context 0), from the model of fe25066 on evaluation contexts 0-2 of setting_a, seed 0
BEFORE = {
    "aehrl4": (298628, [-285.145355, -265.613892, -206.651596, -230.637848],
               [6, 0, 1, 3, 4, 2, 5, 0, 3, 0], [3, 3, 3, 3, 3, 3, 3, 3, 3, 3]),
    "athrl4": (276964, [-285.145355, -263.914825, -253.205658, -265.142609],
               [6, 0, 1, 3, 4, 2, 5, 0, 3, 0], [1, 1, 0, 1, 0, 2, 0, 2, 0, 2]),
    "hrl4": (176356, [-263.917358, -268.375641, -243.817505, -267.850067],
             [0, 1, 1, 4, 1, 1, 1, 1, 1, 1], [5, 5, 0, 5, 0, 0, 0, 0, 0, 0]),
    "atrl": (79009, [-935.981506], [2, 5, 5, 2, 2, 2, 2, 2, 2, 2], [4, 3, 3, 3, 3, 3, 3, 4, 4, 3]),
    "aehrl2": (154370, [-731.753174, -254.480103], [0, 0, 1, 0, 0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
}


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_the_paper_switch_reproduces_the_model_before_the_extensions(build, batch_a, name):
    import yaml

    data = yaml.safe_load((ROOT / "hierarchies" / f"{name}.yaml").read_text())
    params, logp, robot, detect = BEFORE[name]
    policy = build({**data, "paper": True})
    with torch.no_grad():
        out = policy(batch_a, greedy=True)
    assert sum(p.numel() for p in policy.parameters()) == params
    assert [round(float(t.sum()), 3) for t in out.logp] == pytest.approx([round(v, 3) for v in logp], abs=2e-3)
    assert out.actions["robot"][0, :10].tolist() == robot and out.actions["detect"][0, :10].tolist() == detect
    assert all(p is None for p in out.plans)  # no plan-state reaches any option
    default = build(data)
    assert sum(p.numel() for p in default.parameters()) != params  # the switch is what changes it


def test_attention_learns_to_select_the_one_token_that_holds_the_answer():
    """A synthetic task: 20 random tokens, one of them marked; the answer is a feature of the marked one.
    Uniform attention cannot solve it (the marked token is a 1/20 share); selective attention can."""
    from aehrl_core.models.encoders.hca import AttentionConfig, AttributeAttention

    torch.manual_seed(0)
    d, f, batch = 16, 20, 64
    block = AttributeAttention(d, AttentionConfig(heads=1, tied_init=None), action_value=False)
    head = torch.nn.Linear(d, 1)
    opt = torch.optim.Adam([*block.parameters(), *head.parameters()], lr=3e-3)
    gen = torch.Generator().manual_seed(1)

    def sample():
        x = torch.randn(batch, f, d, generator=gen)
        x[..., 0] = 0.0
        marked = torch.randint(0, f, (batch,), generator=gen)
        x[torch.arange(batch), marked, 0] = 3.0  # the marker
        query = torch.zeros(batch, 1, d)
        query[..., 0] = 1.0
        return query, x, x[torch.arange(batch), marked, 1]

    def entropy(weights):
        return float(-(weights * weights.clamp(min=1e-12).log()).sum(-1).mean() / math.log(f))

    query, x, _ = sample()
    _, before = block(query, x, None)
    for _ in range(400):
        query, x, target = sample()
        c, _ = block(query, x, None)
        loss = ((head(c).squeeze(-1).squeeze(-1) - target) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    query, x, target = sample()
    c, after = block(query, x, None)
    assert entropy(before) > 0.9  # uniform at first
    assert entropy(after) < 0.5, entropy(after)
    assert float(((head(c).squeeze(-1).squeeze(-1) - target) ** 2).mean()) < 0.25  # and it answers
