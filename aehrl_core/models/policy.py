"""The intra-option policy (SPEC 6.4): a GRU run over the POIs in context order, pointer heads per field.

At POI ``t`` the GRU reads ``c_w``, the POI's row of ``c_ts`` and the embedding of this option's own
decision at ``t - 1`` (a learned start token at ``t = 0``). Each field's logits score its candidates'
tokens (robots or humans from ``c_rc``/``c_hf`` plus a learned auto/onboard token) against the state,
so one network serves any team size. Fields of one POI are decoded in the order listed, each
conditioned on the fields chosen before it there.

Running loads (LEARNING-NOTES: they help the decoder) enter the candidates' keys: how many of this
option's earlier POIs chose the candidate (scaled by candidates / POIs) and, for robots, the distance
from this POI to the centroid of, and to the last of, the robot's earlier POIs. They come from this
option's own decisions only: upper options still reach it only through ``A_pre``.

Two paths compute the same distribution: :meth:`GRUPolicy.forward` without actions decodes step by
step (sampling or greedy); with actions it scores them in one vectorised pass (teacher forcing,
what PPO's update uses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from pydantic import Field
from torch import nn

from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.candidates import FieldTokens, gather_rows
from aehrl_core.models.shapes import check

N_LOAD = 3


class GRUPolicyConfig(StrictModel):
    logit_clip: float = Field(10.0, gt=0)  #: logits are ``clip * tanh(q.k / (sqrt(d) clip))``, a soft cap
    load_features: bool = True  #: running loads of this option's own decisions in the keys


@dataclass
class DecodeOut:
    """Shapes: actions[field] (B, j) long; logp, entropy (B, j, n_fields) in the option's field order."""

    actions: dict[str, torch.Tensor]
    logp: torch.Tensor
    entropy: torch.Tensor


def teacher_loads(onehot: torch.Tensor, xy: torch.Tensor, spatial: bool) -> torch.Tensor:
    """Load features before each POI from known decisions. Shapes: onehot (B, j, n), xy (B, j, 2) -> (B, j, n, 3)."""
    b, j, n = onehot.shape
    count = onehot.cumsum(dim=1) - onehot
    feats = [count * (n / j)]
    if spatial:
        here = xy.unsqueeze(2)  # (B, j, 1, 2)
        placed = onehot.unsqueeze(-1) * here
        total = placed.cumsum(dim=1) - placed
        has = (count > 0).to(xy.dtype)
        centroid = total / count.clamp(min=1.0).unsqueeze(-1)
        feats.append(((here - centroid) ** 2).sum(-1).sqrt() * has)
        steps = torch.arange(1, j + 1, dtype=onehot.dtype, device=onehot.device).view(1, j, 1)
        last = torch.cummax(onehot * steps, dim=1).values
        last = torch.cat([torch.zeros_like(last[:, :1]), last[:, :-1]], dim=1).long()  # exclusive: 1-based, 0 none
        where = (last - 1).clamp(min=0).view(b, j * n, 1).expand(b, j * n, 2)
        last_xy = xy.gather(1, where).view(b, j, n, 2)
        feats.append(((here - last_xy) ** 2).sum(-1).sqrt() * (last > 0).to(xy.dtype))
    else:
        feats += [torch.zeros_like(count), torch.zeros_like(count)]
    return torch.stack(feats, dim=-1)


class _StepLoads:
    """The same features, kept up to date while decoding step by step."""

    def __init__(self, b: int, n: int, j: int, spatial: bool, like: torch.Tensor) -> None:
        self.count = like.new_zeros(b, n)
        self.total = like.new_zeros(b, n, 2)
        self.last = like.new_zeros(b, n, 2)
        self.spatial, self.scale = spatial, n / j

    def features(self, xy_t: torch.Tensor) -> torch.Tensor:
        """Shapes: xy_t (B, 2) -> (B, n, 3)."""
        f0 = self.count * self.scale
        if not self.spatial:
            return torch.stack([f0, torch.zeros_like(f0), torch.zeros_like(f0)], dim=-1)
        has = (self.count > 0).to(xy_t.dtype)
        here = xy_t.unsqueeze(1)
        centroid = self.total / self.count.clamp(min=1.0).unsqueeze(-1)
        f1 = ((here - centroid) ** 2).sum(-1).sqrt() * has
        f2 = ((here - self.last) ** 2).sum(-1).sqrt() * has
        return torch.stack([f0, f1, f2], dim=-1)

    def add(self, onehot: torch.Tensor, xy_t: torch.Tensor) -> None:
        """Shapes: onehot (B, n), xy_t (B, 2)."""
        self.count = self.count + onehot
        placed = onehot.unsqueeze(-1) * xy_t.unsqueeze(1)
        self.total = self.total + placed
        self.last = torch.where(onehot.unsqueeze(-1) > 0, xy_t.unsqueeze(1).expand_as(self.last), self.last)


class GRUPolicy(nn.Module):
    """Shapes: c[a] (B, n_a, d), c_w (B, d), task_xy (B, j, 2), actions[field] (B, j) -> DecodeOut."""

    Config = GRUPolicyConfig

    def __init__(self, d: int, fields: list[DecisionField], config: GRUPolicyConfig | None = None) -> None:
        super().__init__()
        self.d, self.fields = d, list(fields)
        self.config = config or GRUPolicyConfig()
        self.tokens = FieldTokens(self.fields, d)
        self.start = nn.Parameter(torch.randn(d) * 0.1)
        self.h0 = nn.Linear(d, d)
        self.gru = nn.GRU(3 * d, d, batch_first=True)
        names = [f.name for f in self.fields]
        self.query = nn.ModuleDict({f: nn.Linear(d, d) for f in names})
        self.key = nn.ModuleDict({f: nn.Linear(d, d, bias=False) for f in names})
        self.load = nn.ModuleDict({f: nn.Linear(N_LOAD, d, bias=False) for f in names})
        self.embed = nn.ModuleDict({f: nn.Linear(d, d) for f in names})

    def _logits(self, field: DecisionField, q: torch.Tensor, keys: torch.Tensor, loads: torch.Tensor | None
                ) -> torch.Tensor:
        """Shapes: q (B, [j,] d), keys (B, n, d), loads (B, [j,] n, 3) -> (B, [j,] n)."""
        q = self.query[field.name](q)
        if q.dim() == 2:
            score = (q.unsqueeze(1) * keys).sum(-1)
        else:
            score = q @ keys.transpose(1, 2)
        if loads is not None:
            score = score + (loads * (q @ self.load[field.name].weight).unsqueeze(-2)).sum(-1)
        clip = self.config.logit_clip
        return clip * torch.tanh(score / (math.sqrt(self.d) * clip))

    def forward(self, c: dict[str, torch.Tensor], c_w: torch.Tensor, task_xy: torch.Tensor,
                actions: dict[str, torch.Tensor] | None = None, *, greedy: bool = False,
                generator: torch.Generator | None = None) -> DecodeOut:
        c_ts = c["tasks"]
        b, j, d = c_ts.shape
        check(c_w, b, d, name="c_w")
        check(task_xy, b, j, 2, name="task_xy")
        cands = {f.name: self.tokens.candidates(f, c) for f in self.fields}
        keys = {f.name: self.key[f.name](cands[f.name]) for f in self.fields}
        # decision embeddings of every candidate (a Linear commutes with picking a row)
        embeds = {f.name: self.embed[f.name](cands[f.name]) for f in self.fields}
        h = torch.tanh(self.h0(c_w)).unsqueeze(0)
        if actions is not None:
            return self._score(c_ts, c_w, task_xy, cands, keys, embeds, h, actions)
        return self._decode(c_ts, c_w, task_xy, cands, keys, embeds, h, greedy, generator)

    def _score(self, c_ts, c_w, task_xy, cands, keys, embeds, h, actions) -> DecodeOut:
        b, j, d = c_ts.shape
        chosen = {}
        for f in self.fields:
            check(actions[f.name], b, j, name=f"actions[{f.name}]")
            chosen[f.name] = gather_rows(embeds[f.name], actions[f.name])
        step = sum(chosen.values())
        prev = torch.cat([self.start.expand(b, 1, d), step[:, :-1]], dim=1)
        g, _ = self.gru(torch.cat([c_w.unsqueeze(1).expand(b, j, d), c_ts, prev], dim=-1), h)
        q, logps, ents = g, [], []
        for f in self.fields:
            n = cands[f.name].shape[1]
            loads = None
            if self.config.load_features:
                onehot = nn.functional.one_hot(actions[f.name], n).to(c_ts.dtype)
                loads = teacher_loads(onehot, task_xy, f.candidates == "robots")
            logp_all = torch.log_softmax(self._logits(f, q, keys[f.name], loads), dim=-1)
            logps.append(logp_all.gather(-1, actions[f.name].unsqueeze(-1)).squeeze(-1))
            ents.append(-(logp_all.exp() * logp_all).sum(-1))
            q = q + chosen[f.name]
        return DecodeOut(dict(actions), torch.stack(logps, -1), torch.stack(ents, -1))

    def _decode(self, c_ts, c_w, task_xy, cands, keys, embeds, h, greedy, generator) -> DecodeOut:
        b, j, d = c_ts.shape
        rows = torch.arange(b, device=c_ts.device)
        loads = {f.name: _StepLoads(b, cands[f.name].shape[1], j, f.candidates == "robots", c_ts)
                 for f in self.fields} if self.config.load_features else None
        out = {f.name: [] for f in self.fields}
        logps, ents = [], []
        prev = self.start.expand(b, d)
        for t in range(j):
            g, h = self.gru(torch.cat([c_w, c_ts[:, t], prev], dim=-1).unsqueeze(1), h)
            q, step = g[:, 0], 0
            lp_t, en_t = [], []
            for f in self.fields:
                xy_t = task_xy[:, t]
                feats = loads[f.name].features(xy_t) if loads is not None else None
                logp_all = torch.log_softmax(self._logits(f, q, keys[f.name], feats), dim=-1)
                if greedy:
                    a = logp_all.argmax(-1)
                else:
                    a = torch.multinomial(logp_all.exp(), 1, generator=generator).squeeze(-1)
                lp_t.append(logp_all.gather(-1, a.unsqueeze(-1)).squeeze(-1))
                en_t.append(-(logp_all.exp() * logp_all).sum(-1))
                e = embeds[f.name][rows, a]
                q, step = q + e, step + e
                out[f.name].append(a)
                if loads is not None:
                    loads[f.name].add(nn.functional.one_hot(a, cands[f.name].shape[1]).to(c_ts.dtype), xy_t)
            prev = step
            logps.append(torch.stack(lp_t, -1))
            ents.append(torch.stack(en_t, -1))
        actions = {name: torch.stack(v, dim=1) for name, v in out.items()}
        return DecodeOut(actions, torch.stack(logps, 1), torch.stack(ents, 1))
