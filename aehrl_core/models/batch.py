"""A batch of contexts as tensors (all of one team size: one setting per batch)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import PlanStateHook, Scenario

ATTRIBUTES = ("humans", "robots", "tasks")


@dataclass(frozen=True)
class ContextBatch:
    """Per-entity features and task positions.

    Shapes: humans (B, k, h), robots (B, i, r), tasks (B, j, w), task_xy (B, j, 2) in area units;
    plan_inputs[name] (B, ...): what the scenario's plan-state hook reads (empty without one).
    """

    humans: torch.Tensor
    robots: torch.Tensor
    tasks: torch.Tensor
    task_xy: torch.Tensor
    plan_inputs: dict[str, torch.Tensor] = field(default_factory=dict)

    @property
    def size(self) -> int:
        return self.tasks.shape[0]

    @property
    def counts(self) -> dict[str, int]:
        return {a: getattr(self, a).shape[1] for a in ATTRIBUTES}

    def attribute(self, name: str) -> torch.Tensor:
        return getattr(self, name)

    def _map(self, fn) -> ContextBatch:
        return ContextBatch(*(fn(t) for t in (self.humans, self.robots, self.tasks, self.task_xy)),
                            {k: fn(v) for k, v in self.plan_inputs.items()})

    def index(self, rows: torch.Tensor | slice) -> ContextBatch:
        return self._map(lambda t: t[rows])

    def repeat(self, n: int) -> ContextBatch:
        """Each context ``n`` times in a row (``b0 b0 b1 b1 ...``), for several samples per context."""
        return self._map(lambda t: t.repeat_interleave(n, dim=0))

    def to(self, device: torch.device | str) -> ContextBatch:
        return self._map(lambda t: t.to(device))

    @classmethod
    def cat(cls, batches: Sequence[ContextBatch]) -> ContextBatch:
        """One batch of the contexts of ``batches``, in order."""
        return cls(*(torch.cat([getattr(b, a) for b in batches]) for a in (*ATTRIBUTES, "task_xy")),
                   {k: torch.cat([b.plan_inputs[k] for b in batches]) for k in batches[0].plan_inputs})

    @classmethod
    def from_contexts(cls, scenario: Scenario, contexts: Sequence[Context]) -> ContextBatch:
        feats = [scenario.features(c) for c in contexts]
        sizes = {tuple(f[a].shape[0] for a in ATTRIBUTES) for f in feats}
        if len(sizes) != 1:
            raise ValueError(f"a batch needs one team size, got {sorted(sizes)}")
        stack = {a: torch.from_numpy(np.stack([f[a] for f in feats])) for a in ATTRIBUTES}
        xy = torch.tensor([[(t.x / c.area[0], t.y / c.area[1]) for t in c.tasks] for c in contexts],
                          dtype=torch.float32)
        inputs = ({k: torch.from_numpy(v) for k, v in scenario.plan_inputs(contexts).items()}
                  if isinstance(scenario, PlanStateHook) else {})
        return cls(stack["humans"], stack["robots"], stack["tasks"], xy, inputs)
