"""What a scenario's plan-state hook returns (docs/model.md §6.6): the implications of the decisions so far.

A scenario offers ``plan_inputs(contexts)`` (arrays the estimates need, carried by the
:class:`~aehrl_core.models.batch.ContextBatch`) and ``plan_state(inputs, decisions, previous)`` (``previous``: the plan-state of fewer decisions of the
same plans, or None); a scenario
without them has no plan-state, and the networks fall back to what they see without it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import torch


@dataclass
class PlanState:
    """Shapes: tasks (B, j, p_t), humans (B, k, p_h), robots (B, i, p_r) scaled to O(1);
    jobs[field] = (start, seconds), each (B, j): the job a human chosen in ``field`` at a task would do,
    estimated; ready (B, j): the seconds at which each task's image is estimated to be ready."""

    tasks: torch.Tensor
    humans: torch.Tensor
    robots: torch.Tensor
    jobs: dict[str, tuple[torch.Tensor, torch.Tensor]]
    ready: torch.Tensor
    window_s: float = 300.0  #: the window in which the running loads count a human's busy share
    #: a job ending after this scores nothing (None: no deadline); the running loads then time a human's next job
    #: by its end against it
    deadline_s: float | None = None
    private: dict[str, Any] = field(default_factory=dict)  #: the scenario's own, e.g. routes to reuse

    def rows(self, attribute: str) -> torch.Tensor:
        return getattr(self, attribute)

    def index(self, rows: torch.Tensor | slice) -> PlanState:
        """The plan-state of some of the batch's plans (a minibatch)."""
        return PlanState(self.tasks[rows], self.humans[rows], self.robots[rows],
                         {f: (s[rows], t[rows]) for f, (s, t) in self.jobs.items()}, self.ready[rows], self.window_s,
                         self.deadline_s)
        # ``private`` stays behind: it describes the whole batch


def window_overlap(start: torch.Tensor, seconds: torch.Tensor, window_s: float) -> torch.Tensor:
    """``[t, u]``: seconds of job ``u`` inside the ``window_s`` before job ``t`` starts (no queueing).
    Shapes: start, seconds (B, m) -> (B, m, m)."""
    end = start + seconds
    hi, lo = start.unsqueeze(2), (start - window_s).unsqueeze(2)
    return (torch.minimum(end.unsqueeze(1), hi) - torch.maximum(start.unsqueeze(1), lo)).clamp(min=0.0)
