"""One PPO iteration's plans on their way from the policy to its update: :class:`Sampled` while the simulator workers
score them, :class:`Rollout` once scored, with their advantages (``trainer.py`` makes both)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import torch

from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.hierarchy import HierarchicalPolicy, PolicyOut
from aehrl_core.train.rollout import Pending


@dataclass
class Sampled:
    """One iteration's plans, sampled and handed to the simulator workers (``scores`` pending): what PPO's update
    learns from once the scores are in. ``seeds``: per context, its plans' reward seeds (``reward: sampled``).

    Shapes: contexts (B contexts); out.actions[field] (B * N, j)."""

    iteration: int
    keys: list
    contexts: ContextBatch
    out: PolicyOut
    seeds: list[list[int]] | None
    scores: Pending


@dataclass
class Rollout:
    """One iteration's plans for PPO's update: ``samples`` plans of each context of ``contexts``, in a row
    (``c0 c0 c1 c1 ...``), what the policy gave for them, their advantages and their rewards.

    Shapes: out.logp[o] (B * N, j, f_o); advantages (B * N, n_options); rewards (B * N,).
    """

    contexts: ContextBatch
    samples: int
    out: PolicyOut
    advantages: torch.Tensor
    rewards: torch.Tensor

    @property
    def size(self) -> int:
        return self.rewards.shape[0]

    @functools.cached_property
    def plans(self) -> ContextBatch:
        """Each context once per plan."""
        return self.contexts.repeat(self.samples)

    def rescore(self, policy: HierarchicalPolicy, idx: torch.Tensor | None) -> PolicyOut:
        """The policy's distribution over the plans ``idx``; None: every plan in order, each context encoded once
        where an option allows."""
        out = self.out
        if idx is None:
            return policy(self.contexts, out.actions, repeat=self.samples, plans=out.plans)
        plans = [None if p is None else p.index(idx) for p in out.plans] if out.plans else None
        return policy(self.plans.index(idx), {f: a[idx] for f, a in out.actions.items()}, plans=plans)
