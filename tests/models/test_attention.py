"""Attention capture for inspection: ``policy(batch, return_attention=True).attention``.

Per option with an attention encoder (hca, cross_attention) and per target attribute, the weights
are ``(B, H, n_a, F)`` with ``F = k + i + j`` fused tokens (humans, robots, tasks), a distribution
over the fused tokens for every head and every target entity. Options without attention (HRL's
``none`` encoder) have no entry.
"""

from __future__ import annotations

import pytest
import torch

MIXED = {
    "name": "mixed",
    "options": [
        {"name": "robot", "fields": ["robot"], "encoder": {"type": "none"}},
        {"name": "humans", "fields": ["nav", "capture"], "encoder": {"type": "cross_attention", "heads": 4}},
        {"name": "detect", "fields": ["detect"], "encoder": {"type": "hca", "heads": 1},
         "predecessors": ["robot", "humans"]},
    ],
}


def assert_distributions(weights: dict[str, torch.Tensor], batch, heads: int) -> None:
    counts = batch.counts
    f = sum(counts.values())
    assert set(weights) == {"humans", "robots", "tasks"}
    for attribute, w in weights.items():
        assert w.shape == (batch.size, heads, counts[attribute], f), attribute
        assert (w >= 0).all()
        assert torch.allclose(w.sum(-1), torch.ones(w.shape[:-1]), atol=1e-5)


def test_every_aehrl4_option_reports_its_attention(build, batch_a):
    policy = build("aehrl4")
    with torch.no_grad():
        out = policy(batch_a, greedy=True, return_attention=True)
    assert list(out.attention) == ["robot", "nav", "capture", "detect"]
    for weights in out.attention.values():
        assert_distributions(weights, batch_a, heads=2)


def test_only_attention_options_report_and_heads_follow_the_config(build, batch_a):
    policy = build(MIXED)
    with torch.no_grad():
        out = policy(batch_a, greedy=True, return_attention=True)
    assert list(out.attention) == ["humans", "detect"]
    assert_distributions(out.attention["humans"], batch_a, heads=4)
    assert_distributions(out.attention["detect"], batch_a, heads=1)


@pytest.mark.parametrize("name", ["hrl4", "aehrl4"])
def test_attention_is_captured_only_when_asked(build, batch_a, name):
    policy = build(name)
    with torch.no_grad():
        plain = policy(batch_a, greedy=True)
        asked = policy(batch_a, greedy=True, return_attention=True)
    assert plain.attention is None
    assert len(asked.attention) == {"hrl4": 0, "aehrl4": 4}[name]
    # asking for the weights changes nothing else
    assert all(torch.equal(plain.actions[f], asked.actions[f]) for f in plain.actions)
    assert torch.equal(plain.values, asked.values)
