"""The ``none`` encoder of the HRL ablation: the recurrent embedding itself, mean pooled."""

from __future__ import annotations

import torch
from torch import nn

from aehrl_core.models.encoders import EncoderOut, mean_pool


class PoolingEncoder(nn.Module):
    """No attention: c[a] = x[a]. Shapes: x[a] (B, n_a, d) -> EncoderOut(c = x, c_w (B, d))."""

    Config = None
    uses_predecessors = False

    def __init__(self, d: int, config: None = None) -> None:
        super().__init__()
        del d, config

    def forward(self, x: dict[str, torch.Tensor], a_pre: torch.Tensor | None = None, *,
                return_attention: bool = False) -> EncoderOut:
        del a_pre, return_attention
        return EncoderOut(c=dict(x), c_w=mean_pool(x), attention=None)
