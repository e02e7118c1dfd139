"""The intra-option policy (SPEC 6.4): a GRU run over the POIs in context order, pointer heads per field.

At POI ``t`` the GRU reads ``c_w``, the POI's row of ``c_ts`` and the embedding of this option's own
decision at ``t - 1`` (a learned start token at ``t = 0``). Each field's logits score its candidates'
tokens (robots or humans from ``c_rc``/``c_hf`` plus a learned auto/onboard token) against the state,
so one network serves any team size. Fields of one POI are decoded in the order listed, each
conditioned on the fields chosen before it there.

Running loads (LEARNING-NOTES: they help the decoder) enter the candidates' keys: how many of this
option's earlier POIs chose the candidate (scaled by candidates / POIs) and, for robots, the distance
from this POI to the centroid of, and to the last of, the robot's earlier POIs. With ``time_loads``
(SPEC 6.4; off under a hierarchy's ``paper: true``) they are in seconds where the scenario's
plan-state estimates jobs: for a human candidate the hours this option's earlier decisions gave it,
the busy share of its window before this POI's job and the hour at which that job would start behind
them (with a deadline: the hours by which it would end after the deadline, so a late job shows as
such); for a robot also the route length so far. They come from this option's own decisions and the
plan-state's estimates: upper options still reach it only through ``A_pre`` and that plan-state.
With ``order: time`` the GRU walks the POIs in the plan-state's estimated image-ready order.

Two paths compute the same distribution: :meth:`GRUPolicy.forward` without actions decodes step by
step (sampling or greedy); with actions it scores them in one vectorised pass (teacher forcing,
what PPO's update uses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import torch
from pydantic import Field
from torch import nn

from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.candidates import FieldTokens, gather_rows
from aehrl_core.models.plan_state import PlanState, window_overlap
from aehrl_core.models.shapes import check

N_LOAD = 3
N_TIME_LOAD = 4
HOUR = 3600.0


class GRUPolicyConfig(StrictModel):
    logit_clip: float = Field(10.0, gt=0)  #: logits are ``clip * tanh(q.k / (sqrt(d) clip))``, a soft cap
    load_features: bool = True  #: running loads of this option's own decisions in the keys
    time_loads: bool = True  #: loads in seconds from the plan-state's job estimates (SPEC 6.4)
    order: Literal["context", "time"] = "time"  #: the POIs' walk: context order or estimated image-ready time


@dataclass
class DecodeOut:
    """Shapes: actions[field] (B, j) long; logp, entropy (B, j, n_fields) in the option's field order."""

    actions: dict[str, torch.Tensor]
    logp: torch.Tensor
    entropy: torch.Tensor


def _exclusive_cumsum(t: torch.Tensor) -> torch.Tensor:
    return t.cumsum(dim=1) - t


def teacher_loads(onehot: torch.Tensor, xy: torch.Tensor, spatial: bool, *, time: bool = False,
                  job: tuple[torch.Tensor, torch.Tensor] | None = None, window_s: float = 300.0,
                  deadline_s: float | None = None, offset: int = 0) -> torch.Tensor:
    """Load features before each POI from known decisions, in walk order.

    Shapes: onehot (B, j, n), xy (B, j, 2), job = (start, seconds) each (B, j) -> (B, j, n, 3 or 4).
    ``offset`` candidates (the token) get no time features. The last time feature is the hour the job would
    begin behind the candidate's earlier ones; with ``deadline_s``, the hours by which it would end after it.
    """
    b, j, n = onehot.shape
    count = _exclusive_cumsum(onehot)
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
        to_last = ((here - last_xy) ** 2).sum(-1).sqrt() * (last > 0).to(xy.dtype)
        feats.append(to_last)
        if time:
            feats.append(_exclusive_cumsum(onehot * to_last))  # route length so far
    elif time and job is not None:
        start, seconds = job
        busy = _exclusive_cumsum(onehot * seconds.unsqueeze(-1))  # (B, j, n) seconds before each POI
        share = (window_overlap(start, seconds, window_s).tril(-1) @ onehot / window_s).clamp(max=1.0)
        when = _clock(torch.maximum(start.unsqueeze(-1), busy), seconds.unsqueeze(-1), deadline_s)
        mask = _entity_mask(n, offset, onehot)
        feats += [busy / HOUR * mask, share * mask, when / HOUR * mask]
    else:
        feats += [torch.zeros_like(count)] * (N_TIME_LOAD - 1 if time else 2)
    return torch.stack(feats, dim=-1)


def _clock(begins: torch.Tensor, seconds: torch.Tensor, deadline_s: float | None) -> torch.Tensor:
    """When a candidate's next job would begin (seconds), or with a deadline how long after it that job would end."""
    return begins if deadline_s is None else begins + seconds - deadline_s


def _entity_mask(n: int, offset: int, like: torch.Tensor) -> torch.Tensor:
    mask = like.new_ones(n)
    mask[:offset] = 0.0
    return mask


class _StepLoads:
    """The same features, kept up to date while decoding step by step."""

    def __init__(self, b: int, n: int, j: int, spatial: bool, like: torch.Tensor, *, time: bool = False,
                 job: tuple[torch.Tensor, torch.Tensor] | None = None, window_s: float = 300.0,
                 deadline_s: float | None = None, offset: int = 0) -> None:
        self.count = like.new_zeros(b, n)
        self.total = like.new_zeros(b, n, 2)
        self.last = like.new_zeros(b, n, 2)
        self.route = like.new_zeros(b, n)
        self.spatial, self.scale, self.time, self.job, self.deadline_s = spatial, n / j, time, job, deadline_s
        if time and job is not None and not spatial:
            self.busy = like.new_zeros(b, n)
            self.history = like.new_zeros(b, j, n)
            self.overlap = window_overlap(job[0], job[1], window_s).tril(-1)
            self.window_s = window_s
            self.mask = _entity_mask(n, offset, like)
        self._to_last = None

    def features(self, t: int, xy_t: torch.Tensor) -> torch.Tensor:
        """Shapes: xy_t (B, 2) -> (B, n, 3 or 4)."""
        f0 = self.count * self.scale
        zero = torch.zeros_like(f0)
        if self.spatial:
            has = (self.count > 0).to(xy_t.dtype)
            here = xy_t.unsqueeze(1)
            centroid = self.total / self.count.clamp(min=1.0).unsqueeze(-1)
            f1 = ((here - centroid) ** 2).sum(-1).sqrt() * has
            self._to_last = ((here - self.last) ** 2).sum(-1).sqrt() * has
            extra = [self.route] if self.time else []
            return torch.stack([f0, f1, self._to_last, *extra], dim=-1)
        if self.time and self.job is not None:
            start, seconds = self.job
            share = ((self.overlap[:, t].unsqueeze(1) @ self.history).squeeze(1) / self.window_s).clamp(max=1.0)
            when = _clock(torch.maximum(start[:, t].unsqueeze(-1), self.busy), seconds[:, t].unsqueeze(-1),
                          self.deadline_s)
            return torch.stack([f0, self.busy / HOUR * self.mask, share * self.mask, when / HOUR * self.mask], -1)
        return torch.stack([f0] + [zero] * (N_TIME_LOAD - 1 if self.time else 2), dim=-1)

    def add(self, t: int, onehot: torch.Tensor, xy_t: torch.Tensor) -> None:
        """Shapes: onehot (B, n), xy_t (B, 2)."""
        self.count = self.count + onehot
        placed = onehot.unsqueeze(-1) * xy_t.unsqueeze(1)
        self.total = self.total + placed
        self.last = torch.where(onehot.unsqueeze(-1) > 0, xy_t.unsqueeze(1).expand_as(self.last), self.last)
        if self.spatial and self.time and self._to_last is not None:
            self.route = self.route + onehot * self._to_last
        if self.time and self.job is not None and not self.spatial:
            self.busy = self.busy + onehot * self.job[1][:, t].unsqueeze(-1)
            self.history = torch.cat([self.history[:, :t], onehot.unsqueeze(1), self.history[:, t + 1:]], 1)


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
        width = N_TIME_LOAD if self.config.time_loads else N_LOAD
        self.load = nn.ModuleDict({f: nn.Linear(width, d, bias=False) for f in names})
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
                actions: dict[str, torch.Tensor] | None = None, *, plan: PlanState | None = None,
                greedy: bool = False, generator: torch.Generator | None = None) -> DecodeOut:
        c_ts = c["tasks"]
        b, j, d = c_ts.shape
        check(c_w, b, d, name="c_w")
        check(task_xy, b, j, 2, name="task_xy")
        cands = {f.name: self.tokens.candidates(f, c) for f in self.fields}
        keys = {f.name: self.key[f.name](cands[f.name]) for f in self.fields}
        # decision embeddings of every candidate (a Linear commutes with picking a row)
        embeds = {f.name: self.embed[f.name](cands[f.name]) for f in self.fields}
        h = torch.tanh(self.h0(c_w)).unsqueeze(0)
        jobs = {f.name: plan.jobs[f.name] for f in self.fields if plan is not None and f.name in plan.jobs} \
            if self.config.time_loads else {}
        clock = (plan.window_s, plan.deadline_s) if plan is not None else (300.0, None)
        walk = None
        if self.config.order == "time" and plan is not None:  # walk in estimated image-ready order
            walk = torch.argsort(plan.ready, dim=1, stable=True)
            c_ts, task_xy = _take(c_ts, walk), _take(task_xy, walk)
            jobs = {f: (_take(s, walk), _take(t, walk)) for f, (s, t) in jobs.items()}
            if actions is not None:
                actions = {f: _take(a, walk) for f, a in actions.items()}
        if actions is not None:
            out = self._score(c_ts, c_w, task_xy, cands, keys, embeds, h, actions, jobs, clock)
        else:
            out = self._decode(c_ts, c_w, task_xy, cands, keys, embeds, h, greedy, generator, jobs, clock)
        if walk is None:
            return out
        back = torch.argsort(walk, dim=1)
        return DecodeOut({f: _take(a, back) for f, a in out.actions.items()}, _take(out.logp, back),
                         _take(out.entropy, back))

    def _loads_of(self, f: DecisionField, jobs, clock: tuple[float, float | None]):
        return {"time": self.config.time_loads, "job": jobs.get(f.name), "window_s": clock[0],
                "deadline_s": clock[1], "offset": f.offset}

    def _score(self, c_ts, c_w, task_xy, cands, keys, embeds, h, actions, jobs, clock) -> DecodeOut:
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
                loads = teacher_loads(onehot, task_xy, f.candidates == "robots", **self._loads_of(f, jobs, clock))
            logp_all = torch.log_softmax(self._logits(f, q, keys[f.name], loads), dim=-1)
            logps.append(logp_all.gather(-1, actions[f.name].unsqueeze(-1)).squeeze(-1))
            ents.append(-(logp_all.exp() * logp_all).sum(-1))
            q = q + chosen[f.name]
        return DecodeOut(dict(actions), torch.stack(logps, -1), torch.stack(ents, -1))

    def _decode(self, c_ts, c_w, task_xy, cands, keys, embeds, h, greedy, generator, jobs, clock) -> DecodeOut:
        b, j, d = c_ts.shape
        rows = torch.arange(b, device=c_ts.device)
        loads = {f.name: _StepLoads(b, cands[f.name].shape[1], j, f.candidates == "robots", c_ts,
                                    **self._loads_of(f, jobs, clock))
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
                feats = loads[f.name].features(t, xy_t) if loads is not None else None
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
                    loads[f.name].add(t, nn.functional.one_hot(a, cands[f.name].shape[1]).to(c_ts.dtype), xy_t)
            prev = step
            logps.append(torch.stack(lp_t, -1))
            ents.append(torch.stack(en_t, -1))
        actions = {name: torch.stack(v, dim=1) for name, v in out.items()}
        return DecodeOut(actions, torch.stack(logps, 1), torch.stack(ents, 1))


def _take(t: torch.Tensor, order: torch.Tensor) -> torch.Tensor:
    """Rows of the POI dimension in ``order``. Shapes: t (B, j, ...), order (B, j) -> (B, j, ...)."""
    index = order.view(*order.shape, *([1] * (t.dim() - 2))).expand_as(t)
    return t.gather(1, index)
