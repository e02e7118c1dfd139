"""A batch of contexts as tensors (all of one team size: one setting per batch)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import torch

from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import PlanStateHook, Scenario

ATTRIBUTES = ("humans", "robots", "tasks")


def team_size(context: Context) -> tuple[int, int, int]:
    """``(humans, robots, tasks)``: contexts of one team size share a batch."""
    return len(context.humans), len(context.robots), len(context.tasks)


def by_size(contexts: Sequence[Context]) -> list[list[int]]:
    """The positions of ``contexts`` grouped by team size, smallest first, each group in order."""
    groups: dict[tuple[int, int, int], list[int]] = {}
    for n, c in enumerate(contexts):
        groups.setdefault(team_size(c), []).append(n)
    return [groups[size] for size in sorted(groups)]


@dataclass(frozen=True)
class ContextBatch:
    """Per-entity features and task positions.

    Shapes: humans (B, k, h), robots (B, i, r), tasks (B, j, w), task_xy (B, j, 2) in area units;
    plan_inputs[name] (B, ...): what the scenario's plan-state hook reads (empty without one);
    reference[field] (B, j) long: a reference plan's decisions (docs/model.md §6.7; empty without one);
    outcome[a] (B, n_a, p_a): that plan's exact outcome (empty without a reference or an outcome hook).
    """

    humans: torch.Tensor
    robots: torch.Tensor
    tasks: torch.Tensor
    task_xy: torch.Tensor
    plan_inputs: dict[str, torch.Tensor] = field(default_factory=dict)
    reference: dict[str, torch.Tensor] = field(default_factory=dict)
    outcome: dict[str, torch.Tensor] = field(default_factory=dict)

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
                            *({k: fn(v) for k, v in d.items()} for d in (self.plan_inputs, self.reference, self.outcome)))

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
                   *({k: torch.cat([getattr(b, d)[k] for b in batches]) for k in getattr(batches[0], d)}
                     for d in ("plan_inputs", "reference", "outcome")))

    def with_reference(self, choices: list[dict[str, np.ndarray]],
                       outcomes: list[dict[str, np.ndarray]] | None = None) -> ContextBatch:
        """This batch with a reference plan per context (index arrays) and, where given, its outcome rows."""
        reference = {f: torch.as_tensor(np.stack([np.asarray(c[f]) for c in choices]), dtype=torch.long)
                     for f in choices[0]}
        outcome = {a: torch.from_numpy(np.stack([o[a] for o in outcomes])) for a in outcomes[0]} if outcomes else {}
        return replace(self, reference=reference, outcome=outcome)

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
