"""Candidate tokens of a decision field: the learned token (auto/onboard) and the entities' rows.

Index convention of :class:`aehrl_core.domain.plan.IndexedPlan`: the token, when the field has
one, is candidate 0; entity ``e`` is ``e + field.offset`` (:attr:`DecisionField.offset`).
"""

from __future__ import annotations

import torch
from torch import nn

from aehrl_core.domain.fields import DecisionField


class FieldTokens(nn.Module):
    """Learned ``auto``/``onboard`` tokens, one per field that has one."""

    def __init__(self, fields: list[DecisionField], d: int) -> None:
        super().__init__()
        self.tokens = nn.ParameterDict({f.name: nn.Parameter(torch.randn(d) * 0.1) for f in fields if f.token})

    def candidates(self, field: DecisionField, c: dict[str, torch.Tensor]) -> torch.Tensor:
        """Shapes: c[kind] (B, n, d) -> (B, n + has_token, d)."""
        rows = c[field.candidates]
        if not field.token:
            return rows
        token = self.tokens[field.name].expand(rows.shape[0], 1, rows.shape[2])
        return torch.cat([token, rows], dim=1)


def gather_rows(candidates: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """The chosen candidate's row per task. Shapes: candidates (B, n, d), index (B, j) -> (B, j, d)."""
    b, j = index.shape
    return candidates.gather(1, index.unsqueeze(-1).expand(b, j, candidates.shape[2]))


def entity_onehot(field: DecisionField, index: torch.Tensor, n_entities: int) -> torch.Tensor:
    """Which entity each task's decision names (the token names none). Shapes: (B, j) -> (B, j, n)."""
    onehot = torch.nn.functional.one_hot(index, n_entities + field.offset).to(torch.float32)
    return onehot[..., field.offset:]
