"""The predecessor action embedding ``A_pre`` of an HCA (docs/model.md §6.2).

``A_pre`` has one row per fused token (humans, robots, tasks, in that order):
- a task's row is the sum over the predecessor options' fields of a per-field Linear of the chosen
  candidate's token (the robot's or human's ``x`` row, or the learned auto/onboard token), plus a
  Linear of the task's plan-state features (6.6) when the scenario has them;
- a robot's or human's row is the mean of the task rows whose upper decisions name it and, unless
  ``paper``, their sum scaled by entities / tasks (so how much is named survives, not only whether),
  plus a Linear of its plan-state features; zeros where nothing names it.
"""

from __future__ import annotations

import torch
from torch import nn

from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.batch import ATTRIBUTES
from aehrl_core.models.candidates import FieldTokens, entity_onehot, gather_rows
from aehrl_core.models.plan_state import PlanState
from aehrl_core.models.shapes import check


class ActionEmbedding(nn.Module):
    """Shapes: x[a] (B, n_a, d), decisions[field] (B, j) long, plan rows (B, n_a, p_a) -> a_pre (B, k + i + j, d)."""

    def __init__(self, fields: list[DecisionField], d: int, *, plan_dims: dict[str, int] | None = None,
                 paper: bool = False) -> None:
        super().__init__()
        self.fields, self.paper = fields, paper
        self.tokens = FieldTokens(fields, d)
        self.linear = nn.ModuleDict({f.name: nn.Linear(d, d) for f in fields})
        self.plan = nn.ModuleDict({a: nn.Linear(n, d, bias=False) for a, n in (plan_dims or {}).items()})

    def forward(self, x: dict[str, torch.Tensor], decisions: dict[str, torch.Tensor],
                plan: PlanState | None = None) -> torch.Tensor:
        tasks = x["tasks"]
        b, j, d = tasks.shape
        task_rows = torch.zeros_like(tasks)
        named = {a: None for a in ("humans", "robots")}
        for f in self.fields:
            index = check(decisions[f.name], b, j, name=f"decisions[{f.name}]")
            task_rows = task_rows + self.linear[f.name](gather_rows(self.tokens.candidates(f, x), index))
            hits = entity_onehot(f, index, x[f.candidates].shape[1])
            named[f.candidates] = hits if named[f.candidates] is None else torch.maximum(named[f.candidates], hits)
        if plan is not None and self.plan:
            task_rows = task_rows + self.plan["tasks"](plan.tasks)
        rows = []
        for a in ATTRIBUTES[:2]:
            n = x[a].shape[1]
            member = named[a]
            row = torch.zeros(b, n, d, dtype=tasks.dtype, device=tasks.device)
            if member is not None:
                total = member.transpose(1, 2) @ task_rows  # (B, n, d)
                row = total / member.sum(dim=1).clamp(min=1.0).unsqueeze(-1)
                if not self.paper:
                    row = row + total * (n / j)
            if plan is not None and self.plan:
                row = row + self.plan[a](plan.rows(a))
            rows.append(row)
        return check(torch.cat(rows + [task_rows], dim=1), b, x["humans"].shape[1] + x["robots"].shape[1] + j, d,
                     name="a_pre")
