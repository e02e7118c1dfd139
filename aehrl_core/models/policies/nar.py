"""The non-autoregressive intra-option policy (docs/model.md §6.7): every POI decided at once against a reference plan.

Given a whole reference plan (the hierarchy's ``reference:``, or the best plan of an earlier pass), the
encoder's tokens already carry what that plan does and how it turns out; so a field's decision at a POI
needs no step-by-step state. Per field, a POI's query (an MLP of its ``c_ts`` row and ``c_w``) scores its
candidates' keys (robots or humans from ``c_rc``/``c_hf``, plus the learned auto/onboard token), and a
learned bias per field (``reference_bias`` at the start) is added on the candidate the reference chose
there: copying the reference is one weight away, and an untrained policy plans what the reference plans.
Fields and POIs are independent given the tokens, so decoding, sampling and scoring given actions are the
same single vectorised pass: one forward instead of one GRU step per POI.
"""

from __future__ import annotations

import math
from typing import ClassVar

import torch
from pydantic import Field
from torch import nn

from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.candidates import FieldTokens
from aehrl_core.models.policies.protocol import DecodeOut
from aehrl_core.models.shapes import check


class NARPolicyConfig(StrictModel):
    logit_clip: float = Field(10.0, gt=0)  #: logits are ``clip * tanh(q.k / (sqrt(d) clip))``, a soft cap
    reference_bias: float = Field(3.0, ge=0, le=50)  #: the logit bonus on the reference's choice at the start
    #: the bonus is ``bias + log(n - 1)`` for a field of n candidates, so that the odds of keeping the reference's
    #: choice against the others, all else equal, are the same at every team size (with a fixed bias a larger team
    #: changes more of the reference); off: ``bias`` alone, as models trained before it have it
    bias_per_candidates: bool = False


class NARPolicy(nn.Module):
    """Shapes: c[a] (B, n_a, d), c_w (B, d), reference[field] (B, j), actions[field] (B, j) -> DecodeOut."""

    Config = NARPolicyConfig
    reads_reference: ClassVar[bool] = True  #: it marks the reference's choice (a hierarchy with a reference needs one)
    reads_plan: ClassVar[bool] = False  #: no plan-state estimates: the reference's exact outcome replaces them
    shares_repeats: ClassVar[bool] = True  #: several plans of one context share one distribution
    mixed_greedy: ClassVar[bool] = True  #: ``greedy`` may be a row mask: greedy and sampled plans in one pass
    proposes: ClassVar[bool] = True  #: :meth:`proposal`: each candidate's logit margin over the reference's choice

    def __init__(self, d: int, fields: list[DecisionField], config: NARPolicyConfig | None = None) -> None:
        super().__init__()
        self.d, self.fields = d, list(fields)
        self.config = config or NARPolicyConfig()
        self.tokens = FieldTokens(self.fields, d)
        names = [f.name for f in self.fields]
        self.query = nn.ModuleDict({f: nn.Sequential(nn.Linear(2 * d, d), nn.ReLU(), nn.Linear(d, d)) for f in names})
        self.key = nn.ModuleDict({f: nn.Linear(d, d) for f in names})
        self.bias = nn.ParameterDict({f: nn.Parameter(torch.tensor(float(self.config.reference_bias)))
                                      for f in names})

    def logits(self, field: DecisionField, c: dict[str, torch.Tensor], c_w: torch.Tensor,
               reference: dict[str, torch.Tensor] | None) -> torch.Tensor:
        """Shapes: -> (B, j, n) over the field's candidates."""
        c_ts = c["tasks"]
        b, j, d = c_ts.shape
        q = self.query[field.name](torch.cat([c_ts, c_w.unsqueeze(1).expand(b, j, d)], dim=-1))
        keys = self.key[field.name](self.tokens.candidates(field, c))
        clip = self.config.logit_clip
        score = clip * torch.tanh((q @ keys.transpose(1, 2)) / (math.sqrt(d) * clip))
        if reference is not None:
            chosen = check(reference[field.name], b, j, name=f"reference[{field.name}]")
            n = keys.shape[1]
            bias = self.bias[field.name] + (math.log(max(n - 1, 1)) if self.config.bias_per_candidates else 0.0)
            score = score + bias * nn.functional.one_hot(chosen, n).to(score.dtype)
        return score

    def proposal(self, c: dict[str, torch.Tensor], c_w: torch.Tensor, reference: dict[str, torch.Tensor]
                 ) -> dict[str, torch.Tensor]:
        """Shapes: -> {field: (B, j, n)}: per POI, each candidate's logit over the reference's choice there (the
        reference bias included, so a candidate must beat the reference's own preference to rank above 0)."""
        out = {}
        for f in self.fields:
            score = self.logits(f, c, c_w, reference)
            out[f.name] = score - score.gather(-1, reference[f.name].unsqueeze(-1))
        return out

    def forward(self, c: dict[str, torch.Tensor], c_w: torch.Tensor, task_xy: torch.Tensor,
                actions: dict[str, torch.Tensor] | None = None, *, plan=None, greedy: bool | torch.Tensor = False,
                generator: torch.Generator | None = None,
                reference: dict[str, torch.Tensor] | None = None, repeat: int = 1) -> DecodeOut:
        """``repeat``: ``c``, ``c_w`` and ``reference`` are per context, and every context is decoded ``repeat`` times
        in a row (its distribution computed once); ``actions`` and a ``greedy`` mask are then per plan."""
        del task_xy, plan  # positions and estimates reach this policy through the tokens
        out, logps, ents = {}, [], []
        drawn = ~greedy if isinstance(greedy, torch.Tensor) else None  # the sampled rows of a (B,) mask
        for f in self.fields:
            logp_all = torch.log_softmax(self.logits(f, c, c_w, reference), dim=-1)
            if repeat > 1:
                logp_all = logp_all.repeat_interleave(repeat, 0)
            b, j, n = logp_all.shape
            if actions is not None:
                a = check(actions[f.name], b, j, name=f"actions[{f.name}]")
            elif drawn is not None:  # the sampled rows draw what a batch of them alone would
                a = logp_all.argmax(-1)
                k = int(drawn.sum())
                if k:
                    a[drawn] = torch.multinomial(logp_all[drawn].exp().reshape(k * j, n), 1,
                                                 generator=generator).view(k, j)
            elif greedy:
                a = logp_all.argmax(-1)
            else:
                a = torch.multinomial(logp_all.exp().reshape(b * j, n), 1, generator=generator).view(b, j)
            out[f.name] = a
            logps.append(logp_all.gather(-1, a.unsqueeze(-1)).squeeze(-1))
            ents.append(-(logp_all.exp() * logp_all).sum(-1))
        return DecodeOut(out, torch.stack(logps, -1), torch.stack(ents, -1))
