"""Recurrent embedding (paper Sec. III-B, docs/model.md §6.1): per attribute a Linear + LeakyReLU, then an
LSTM of ``d`` units over the entities in context order; its per-step outputs are the tokens."""

from __future__ import annotations

import torch
from torch import nn

from aehrl_core.models.batch import ATTRIBUTES, ContextBatch
from aehrl_core.models.shapes import check


class RecurrentEmbedding(nn.Module):
    """One per option. Shapes: humans (B, k, h), robots (B, i, r), tasks (B, j, w) -> each (B, n, d)."""

    def __init__(self, dims: dict[str, int], d: int) -> None:
        super().__init__()
        self.d = d
        self.linear = nn.ModuleDict({a: nn.Linear(dims[a], d) for a in ATTRIBUTES})
        self.lstm = nn.ModuleDict({a: nn.LSTM(d, d, batch_first=True) for a in ATTRIBUTES})
        self.act = nn.LeakyReLU(0.01)

    def forward(self, batch: ContextBatch) -> dict[str, torch.Tensor]:
        out = {}
        for a in ATTRIBUTES:
            feats = batch.attribute(a)
            b, n, _ = feats.shape
            tokens, _ = self.lstm[a](self.act(self.linear[a](feats)))
            out[a] = check(tokens, b, n, self.d, name=f"x_{a}")
        return out


class LinearEmbedding(nn.Module):
    """``embedding: {type: linear}``: per attribute Linear + LeakyReLU + Linear, each entity on its own.

    No recurrence over the entities, so no order among them: renaming or reordering a team reorders the
    tokens and nothing else (what a whole-plan model reads, docs/model.md §6.7). Same shapes as :class:`RecurrentEmbedding`.
    """

    def __init__(self, dims: dict[str, int], d: int) -> None:
        super().__init__()
        self.d = d
        self.mlp = nn.ModuleDict({a: nn.Sequential(nn.Linear(dims[a], d), nn.LeakyReLU(0.01), nn.Linear(d, d))
                                  for a in ATTRIBUTES})

    def forward(self, batch: ContextBatch) -> dict[str, torch.Tensor]:
        out = {}
        for a in ATTRIBUTES:
            feats = batch.attribute(a)
            out[a] = check(self.mlp[a](feats), feats.shape[0], feats.shape[1], self.d, name=f"x_{a}")
        return out


EMBEDDINGS = {"recurrent": RecurrentEmbedding, "linear": LinearEmbedding}
