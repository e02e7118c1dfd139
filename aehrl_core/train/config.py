"""Trainer settings (the ``trainer:`` block of a hierarchy file), validated like every config."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from aehrl_core.domain.base import StrictModel
from aehrl_core.errors import LocatedValueError


class ImitationConfig(StrictModel):
    """The ``imitation:`` block of a PPO trainer: a warm start on a search baseline's plans (train/imitation.py)."""

    iterations: int = Field(0, ge=0)  #: warm-start iterations at the start of training (0: off)
    teacher: str = "local_search"  #: a baseline of the scenario's plugins
    budget: int | None = Field(500, ge=1)  #: the teacher's simulation budget per plan
    steps: int = Field(2, ge=1, le=1000)  #: gradient steps per warm-start iteration
    minibatch: int = Field(128, ge=1, le=1_000_000)  #: teacher plans per gradient step
    #: a folder keeping the teacher's plans: runs of the same seed and scenario (every model of a demo or a
    #: sweep) ask the teacher once; the plans, and so the results, are the same with or without it
    cache: str | None = None
    #: after the search, every entity-valued decision of a field with a token (``auto``, ``onboard``) is set to
    #: the token where the simulator scores that no lower, one pass in task order (at most one simulation
    #: each): decisions that change nothing are taken out of the plans learned, and harmful ones too
    prune: bool = False
    #: from this warm-start iteration on, the scenario's improver (``improve``) searches from the policy's own best plan
    #: (of its greedy plan and ``polish_samples - 1`` sampled ones) and nothing else: expert iteration, so the
    #: plans learned stay close to what the policy already expresses (None: never)
    polish_from: int | None = Field(None, ge=0)
    polish_samples: int = Field(8, ge=1, le=1024)


class PPOConfig(StrictModel):
    """PPO on one-step hierarchical episodes (docs/model.md §6.5). Every option gets the plan's reward."""

    iterations: int = Field(120, ge=1, le=10_000_000)  #: PPO iterations (one batch of rollouts each)
    batch_contexts: int = Field(64, ge=1, le=65536)  #: training contexts per iteration
    samples_per_context: int = Field(8, ge=1, le=1024)  #: plans sampled per context (N)
    #: training contexts cycle over the first N of the training stream (None: a fresh batch every iteration);
    #: with a hierarchy's reference each is planned by the reference once and kept
    context_pool: int | None = Field(None, ge=1, le=10_000_000)
    baseline: Literal["value", "shared"] = "shared"  #: per-option value heads (paper) or the mean of the N plans
    reward: Literal["normalised", "expected", "sampled"] = "normalised"
    epochs: int = Field(2, ge=1, le=100)
    minibatch: int = Field(256, ge=1, le=1_000_000)  #: plans per gradient step
    lr: float = Field(5e-4, gt=0, le=1.0)
    lr_schedule: Literal["constant", "linear", "cosine"] = "cosine"
    lr_final: float = Field(0.1, ge=0, le=1.0)  #: final learning rate as a fraction of ``lr``
    clip: float = Field(0.2, gt=0, le=10.0)
    ratio: Literal["decision", "option"] = "decision"  #: one PPO ratio per decision, or per option's whole sequence
    entropy_coef: float = Field(0.03, ge=0)  #: entropy bonus per decision at the first iteration
    entropy_final: float | None = Field(0.003, ge=0)  #: the bonus at the last iteration, linear between (None: constant)
    value_coef: float = Field(0.5, ge=0)
    max_grad_norm: float = Field(1.0, gt=0)
    normalise_advantages: bool = True
    target_kl: float | None = Field(None, gt=0)  #: stop an iteration's epochs early above this KL
    validate_every: int = Field(10, ge=1)  #: iterations between validations (and checkpoints)
    validation_contexts: int = Field(64, ge=1)
    #: each iteration samples the next one's plans before its update, so the simulator workers score them while this
    #: process learns (one update of policy lag, which PPO's ratio corrects); off: sample, simulate, update in turn
    lookahead: bool = True
    workers: int = Field(2, ge=0, le=256)  #: simulator processes (0: simulate in this process)
    threads: int = Field(2, ge=1, le=256)  #: torch intra-op threads
    imitation: ImitationConfig = ImitationConfig()  #: the first iterations learn a teacher's plans

    @model_validator(mode="after")
    def _consistent(self) -> PPOConfig:
        if self.baseline == "shared" and self.samples_per_context < 2:
            raise LocatedValueError(("samples_per_context",),
                                    "the shared baseline needs at least 2 samples per context")
        return self
