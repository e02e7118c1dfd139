"""Option encoders: ``hca`` (AeHRL), ``cross_attention`` (AtHRL, AtRL, first options), ``none`` (HRL)."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from aehrl_core.models.batch import ATTRIBUTES


@dataclass
class EncoderOut:
    """Option-specific tokens per attribute and the pooled context.

    Shapes: c[a] (B, n_a, d); c_w (B, d); attention[a] (B, H, n_a, F) when asked for, else None.
    """

    c: dict[str, torch.Tensor]
    c_w: torch.Tensor
    attention: dict[str, torch.Tensor] | None = None


def mean_pool(c: dict[str, torch.Tensor]) -> torch.Tensor:
    """c_w: the mean of the three per-attribute means (docs/model.md §6.3). Shapes: c[a] (B, n_a, d) -> (B, d)."""
    return torch.stack([c[a].mean(dim=1) for a in ATTRIBUTES], dim=0).mean(dim=0)
