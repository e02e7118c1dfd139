"""Advantage baselines: the paper's per-option value heads, or a shared per-context mean (POMO-style)."""

from __future__ import annotations

import torch

from aehrl_core.models.shapes import check


def shared_advantages(rewards: torch.Tensor, samples: int) -> torch.Tensor:
    """Reward minus the mean reward of the ``samples`` plans of the same context (rows ``c0 c0 .. c1 c1 ..``).

    Shapes: rewards (B * N,) -> (B * N,).
    """
    check(rewards, rewards.shape[0], name="rewards")
    if rewards.shape[0] % samples:
        raise ValueError(f"{rewards.shape[0]} rewards are not a whole number of groups of {samples}")
    grouped = rewards.view(-1, samples)
    return (grouped - grouped.mean(dim=1, keepdim=True)).reshape(-1)


def value_advantages(rewards: torch.Tensor, values: torch.Tensor) -> torch.Tensor:
    """Reward minus each option's value: one-step episodes, no discounting.

    Shapes: rewards (M,), values (M, n_options) -> (M, n_options).
    """
    check(values, rewards.shape[0], None, name="values")
    return rewards.unsqueeze(1) - values
