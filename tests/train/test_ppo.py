"""PPO's pure functions against hand-computed values."""

import math

import pytest
import torch

from aehrl_core.train.advantages import shared_advantages, value_advantages
from aehrl_core.train.ppo import normalise, ppo_loss, value_loss


def test_ppo_loss_by_hand_clip_active_and_not():
    ratio = torch.tensor([1.1, 0.5, 1.5])
    old = torch.zeros(3)
    new = ratio.log()
    adv = torch.tensor([1.0, -1.0, 2.0])
    loss, clipfrac, kl = ppo_loss(new, old, adv, clip=0.2)
    # unclipped r*A = [1.1, -0.5, 3.0]; clipped = [1.1, 0.8*-1, 1.2*2]; min = [1.1, -0.8, 2.4]
    assert loss.item() == pytest.approx(-(1.1 - 0.8 + 2.4) / 3, abs=1e-6)
    assert clipfrac.item() == pytest.approx(2 / 3)
    want_kl = sum((r - 1) - math.log(r) for r in (1.1, 0.5, 1.5)) / 3
    assert kl.item() == pytest.approx(want_kl, abs=1e-6)


def test_ppo_loss_without_clipping_is_the_policy_gradient_surrogate():
    new = torch.tensor([0.05, -0.05], requires_grad=True)
    loss, clipfrac, _ = ppo_loss(new, torch.zeros(2), torch.tensor([2.0, 1.0]), clip=0.2)
    assert clipfrac.item() == 0.0
    loss.backward()
    assert new.grad.tolist() == pytest.approx([-2.0 * math.exp(0.05) / 2, -1.0 * math.exp(-0.05) / 2], abs=1e-6)


def test_per_decision_ratios_share_the_row_advantage():
    new = torch.zeros(2, 3, 1)
    loss, _, _ = ppo_loss(new, torch.zeros(2, 3, 1), torch.tensor([1.0, 3.0]), clip=0.2)
    assert loss.item() == pytest.approx(-2.0)


@pytest.mark.parametrize("bad", [torch.ones(4, 1), torch.ones(1, 4), torch.ones(3)])
def test_b1_versus_b_mixups_are_refused(bad):
    with pytest.raises(ValueError, match="advantages"):
        ppo_loss(torch.zeros(4), torch.zeros(4), bad, clip=0.2)
    with pytest.raises(ValueError):
        value_loss(torch.zeros(4), bad)
    if bad.dim() == 2:
        with pytest.raises(ValueError):
            normalise(bad)


def test_value_loss_and_normalise():
    assert value_loss(torch.tensor([1.0, 3.0]), torch.tensor([0.0, 1.0])).item() == pytest.approx(2.5)
    x = normalise(torch.tensor([1.0, 2.0, 3.0]))
    assert x.mean().item() == pytest.approx(0.0, abs=1e-7) and x.std().item() == pytest.approx(1.0, abs=1e-6)


def test_shared_baseline_is_the_mean_of_each_contexts_samples():
    r = torch.tensor([1.0, 3.0, 10.0, 20.0])
    assert shared_advantages(r, 2).tolist() == [-1.0, 1.0, -5.0, 5.0]
    with pytest.raises(ValueError):
        shared_advantages(r, 3)


def test_value_baseline_per_option():
    adv = value_advantages(torch.tensor([1.0, 2.0]), torch.tensor([[0.5, 1.0], [2.0, 0.0]]))
    assert adv.tolist() == [[0.5, 0.0], [0.0, 2.0]]
    with pytest.raises(ValueError):
        value_advantages(torch.tensor([1.0, 2.0]), torch.tensor([0.5, 1.0]))
