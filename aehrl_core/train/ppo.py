"""PPO's loss as small pure functions (read top to bottom, as in CleanRL's ``ppo.py``).

Values and advantages are ``(N,)``, never ``(N, 1)``: ``(N,1) - (N,)`` silently broadcasts to
``(N, N)``, so every function here asserts its shapes.
"""

from __future__ import annotations

import torch

from aehrl_core.models.shapes import check


def normalise(x: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
    """Zero mean, unit deviation. Shapes: x (N,) -> (N,)."""
    check(x, x.shape[0], name="advantages")
    if x.numel() < 2:
        return x - x.mean()
    return (x - x.mean()) / (x.std() + eps)


def ppo_loss(new_logp: torch.Tensor, old_logp: torch.Tensor, adv: torch.Tensor, *, clip: float
             ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Clipped surrogate ``-E[min(r A, clip(r, 1-c, 1+c) A)]`` with ``r = exp(new - old)``.

    Shapes: new_logp, old_logp (N, ...) (one ratio per element), adv (N,) -> loss (), clip fraction (), approx KL ().
    Every element of a row shares its row's advantage (a decision of an option gets the option's).
    """
    if new_logp.shape != old_logp.shape:
        raise ValueError(f"log-probs: new {tuple(new_logp.shape)} vs old {tuple(old_logp.shape)}")
    check(adv, new_logp.shape[0], name="advantages")
    a = adv.view(-1, *([1] * (new_logp.dim() - 1)))
    log_ratio = new_logp - old_logp
    ratio = log_ratio.exp()
    surrogate = torch.minimum(ratio * a, ratio.clamp(1.0 - clip, 1.0 + clip) * a)
    with torch.no_grad():
        clipped = ((ratio - 1.0).abs() > clip).float().mean()
        approx_kl = ((ratio - 1.0) - log_ratio).mean()  # the low-variance estimator k3
    return -surrogate.mean(), clipped, approx_kl


def value_loss(values: torch.Tensor, returns: torch.Tensor) -> torch.Tensor:
    """Mean squared error. Shapes: values (N,), returns (N,) -> ()."""
    check(values, returns.shape[0], name="values")
    check(returns, values.shape[0], name="returns")
    return ((values - returns) ** 2).mean()
