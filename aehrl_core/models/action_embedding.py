"""The predecessor action embedding ``A_pre`` of an HCA (SPEC 6.2).

``A_pre`` has one row per fused token (humans, robots, tasks, in that order):
- a task's row is the sum over the predecessor options' fields of a per-field Linear of the chosen
  candidate's token (the robot's or human's ``x`` row, or the learned auto/onboard token);
- a robot's or human's row is the mean of the task rows whose upper decisions name it; zeros where none.
"""

from __future__ import annotations

import torch
from torch import nn

from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.batch import ATTRIBUTES
from aehrl_core.models.candidates import FieldTokens, entity_onehot, gather_rows
from aehrl_core.models.shapes import check


class ActionEmbedding(nn.Module):
    """Shapes: x[a] (B, n_a, d), decisions[field] (B, j) long -> a_pre (B, k + i + j, d)."""

    def __init__(self, fields: list[DecisionField], d: int) -> None:
        super().__init__()
        self.fields = fields
        self.tokens = FieldTokens(fields, d)
        self.linear = nn.ModuleDict({f.name: nn.Linear(d, d) for f in fields})

    def forward(self, x: dict[str, torch.Tensor], decisions: dict[str, torch.Tensor]) -> torch.Tensor:
        tasks = x["tasks"]
        b, j, d = tasks.shape
        task_rows = torch.zeros_like(tasks)
        named = {a: None for a in ("humans", "robots")}
        for f in self.fields:
            index = check(decisions[f.name], b, j, name=f"decisions[{f.name}]")
            task_rows = task_rows + self.linear[f.name](gather_rows(self.tokens.candidates(f, x), index))
            hits = entity_onehot(f, index, x[f.candidates].shape[1])
            named[f.candidates] = hits if named[f.candidates] is None else torch.maximum(named[f.candidates], hits)
        rows = []
        for a in ATTRIBUTES[:2]:
            n = x[a].shape[1]
            member = named[a]
            if member is None:
                rows.append(torch.zeros(b, n, d, dtype=tasks.dtype, device=tasks.device))
                continue
            total = member.transpose(1, 2) @ task_rows  # (B, n, d)
            rows.append(total / member.sum(dim=1).clamp(min=1.0).unsqueeze(-1))
        return check(torch.cat(rows + [task_rows], dim=1), b, x["humans"].shape[1] + x["robots"].shape[1] + j, d,
                     name="a_pre")
