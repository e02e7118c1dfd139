"""The intra-option policy (docs/model.md §6.4): a GRU run over the POIs in context order, pointer heads per field.

At POI ``t`` the GRU reads ``c_w``, the POI's row of ``c_ts`` and the embedding of this option's own
decision at ``t - 1`` (a learned start token at ``t = 0``). Each field's logits score its candidates'
tokens (robots or humans from ``c_rc``/``c_hf`` plus a learned auto/onboard token) against the state,
so one network serves any team size. Fields of one POI are decoded in the order listed, each
conditioned on the fields chosen before it there.

Running loads (they help the decoder) enter the candidates' keys: how many of this
option's earlier POIs chose the candidate (scaled by candidates / POIs) and, for robots, the distance
from this POI to the centroid of, and to the last of, the robot's earlier POIs. With ``time_loads``
(docs/model.md §6.4; off under a hierarchy's ``paper: true``) they are in seconds where the scenario's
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
from typing import ClassVar, Literal

import numpy as np
import torch
from pydantic import Field
from torch import nn

from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.fields import DecisionField
from aehrl_core.models.candidates import FieldTokens, gather_rows
from aehrl_core.models.plan_state import PlanState, window_overlap
from aehrl_core.models.policies.protocol import DecodeOut
from aehrl_core.models.shapes import check

N_LOAD = 3
N_TIME_LOAD = 4
HOUR = 3600.0


class GRUPolicyConfig(StrictModel):
    logit_clip: float = Field(10.0, gt=0)  #: logits are ``clip * tanh(q.k / (sqrt(d) clip))``, a soft cap
    load_features: bool = True  #: running loads of this option's own decisions in the keys
    time_loads: bool = True  #: loads in seconds from the plan-state's job estimates (docs/model.md §6.4)
    order: Literal["context", "time"] = "time"  #: the POIs' walk: context order or estimated image-ready time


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


class _RunningLoads:
    """:func:`teacher_loads` of the decisions so far, kept up to date while decoding (NumPy, float32).

    Shapes: xy (B, j, 2) and job (B, j) each, in walk order; features(t) -> (B, n, 3 or 4); add(t, a (B,)).
    The same formulas as :func:`teacher_loads`, a handful of array operations a step whatever the team size.
    """

    def __init__(self, b: int, n: int, j: int, spatial: bool, xy: np.ndarray, *, time: bool = False,
                 job: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None, window_s: float = 300.0,
                 deadline_s: float | None = None, offset: int = 0) -> None:
        self.rows, self.scale, self.time, self.deadline_s = np.arange(b), np.float32(n / j), time, deadline_s
        self.window_s = np.float32(window_s)
        self.kind = "spatial" if spatial else "job" if time and job is not None else "count"
        self.count = np.zeros((b, n), np.float32)
        if self.kind == "spatial":
            self.xy = xy[:, :, None, None, :]  # (B, j, 1, 1, 2)
            self.total = np.zeros((b, n, 2), np.float32)
            self.points = np.zeros((b, n, 2, 2), np.float32)  # each robot's centroid and last POI
            self.has = np.zeros((b, n, 1), np.float32)
            self.route, self.to_last = np.zeros((b, n), np.float32), np.zeros((b, n), np.float32)
        elif self.kind == "job":
            self.start, self.seconds, self.overlap = job  # overlap (B, j, j): window_overlap(...).tril(-1)
            self.busy = np.zeros((b, n), np.float32)
            self.history = np.zeros((b, j, n), np.float32)
            self.mask = np.ones(n, np.float32)
            self.mask[:offset] = 0.0
        else:
            self.zeros = np.zeros((b, n, (N_TIME_LOAD if time else N_LOAD) - 1), np.float32)

    def features(self, t: int) -> np.ndarray:
        f0 = self.count * self.scale
        if self.kind == "spatial":
            square = (self.xy[:, t] - self.points) ** 2
            dist = np.sqrt(square[..., 0] + square[..., 1]) * self.has  # (B, n, 2): to the centroid, to the last
            self.to_last = dist[..., 1]
            return np.concatenate([f0[..., None], dist, *([self.route[..., None]] if self.time else [])], -1)
        if self.kind == "job":
            share = np.minimum((self.overlap[:, t, None, :] @ self.history)[:, 0] / self.window_s, 1.0)
            when = _clock(np.maximum(self.start[:, t, None], self.busy), self.seconds[:, t, None], self.deadline_s)
            return np.stack([f0, self.busy / HOUR * self.mask, share * self.mask, when / HOUR * self.mask], -1)
        return np.concatenate([f0[..., None], self.zeros], -1)

    def add(self, t: int, a: np.ndarray) -> None:
        rows = self.rows
        self.count[rows, a] += 1.0
        if self.kind == "spatial":
            here = self.xy[:, t, 0, 0]
            self.total[rows, a] += here
            self.points[rows, a, 0] = self.total[rows, a] / self.count[rows, a][:, None]
            self.points[rows, a, 1] = here
            self.has[rows, a] = 1.0
            if self.time:
                self.route[rows, a] += self.to_last[rows, a]
        elif self.kind == "job":
            self.busy[rows, a] += self.seconds[:, t]
            self.history[rows, t, a] = 1.0


class _Head:
    """One field's pointer head, everything but the decisions' share taken out of the step: the candidates'
    keys and embeddings, the query and load weights, and the GRU's input weights applied to each candidate's
    embedding (the next POI's input is the sum of this POI's chosen embeddings). Arrays are NumPy float32.

    Shapes: logp(t, q (B, d)) -> (B, n); chosen(a (B,)) -> (embedding (B, d), its GRU input share (B, 3d)).
    """

    def __init__(self, policy: GRUPolicy, field: DecisionField, keys: torch.Tensor, embeds: torch.Tensor,
                 gate_in: torch.Tensor, loads: _RunningLoads | None) -> None:
        query, d = policy.query[field.name], keys.shape[2]
        self.w_q, self.b_q = _np(query.weight.t()), _np(query.bias)
        self.w_load = _np(policy.load[field.name].weight) if loads is not None else None  # (d, w)
        self.keys, self.embeds = _np(keys), _np(embeds)
        self.gate_in = _np(embeds @ gate_in.t())  # (B, n, 3d)
        self.loads = loads
        self.clip, self.norm = np.float32(policy.config.logit_clip), np.float32(math.sqrt(d) * policy.config.logit_clip)
        self.rows = np.arange(keys.shape[0])

    def logp(self, t: int, q: np.ndarray) -> np.ndarray:
        q = q @ self.w_q + self.b_q
        score = (self.keys @ q[:, :, None])[..., 0]
        if self.loads is not None:
            score = score + (self.loads.features(t) @ (q @ self.w_load)[:, :, None])[..., 0]
        return _log_softmax(self.clip * np.tanh(score / self.norm))

    def chosen(self, t: int, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.loads is not None:
            self.loads.add(t, a)
        return self.embeds[self.rows, a], self.gate_in[self.rows, a]


def _np(t: torch.Tensor) -> np.ndarray:
    return t.detach().to("cpu", torch.float32).numpy()


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


def _log_softmax(x: np.ndarray) -> np.ndarray:
    x = x - x.max(-1, keepdims=True)
    return x - np.log(np.exp(x).sum(-1, keepdims=True))


class _Chooser:
    """``choose(logp (B, n)) -> (B,)``: the argmax, or a sample drawn as ``torch.multinomial`` draws one:
    ``argmax(p / q)`` with ``q ~ Exp(1)`` drawn by torch from ``generator`` in the batch's shape, so the
    same calls give the same samples. ``greedy`` a (B,) bool tensor: those rows greedy, the others sampled."""

    def __init__(self, greedy: bool | torch.Tensor, generator: torch.Generator | None, device: torch.device) -> None:
        self.generator, self.device = generator, device
        if isinstance(greedy, bool):
            self.drawn = None if greedy else slice(None)
        else:
            drawn = np.flatnonzero(~greedy.cpu().numpy())
            self.drawn = drawn if len(drawn) else None

    def __call__(self, logp: np.ndarray) -> np.ndarray:
        a = logp.argmax(-1)
        if self.drawn is not None:
            p = np.exp(logp[self.drawn])
            q = torch.empty(p.shape, device=self.device).exponential_(generator=self.generator)
            a[self.drawn] = (p / _np(q)).argmax(-1)
        return a


class GRUPolicy(nn.Module):
    """Shapes: c[a] (B, n_a, d), c_w (B, d), task_xy (B, j, 2), actions[field] (B, j) -> DecodeOut."""

    Config = GRUPolicyConfig
    mixed_greedy: ClassVar[bool] = True  #: ``greedy`` may be a (B,) row mask (``Capabilities``)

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
                greedy: bool | torch.Tensor = False, generator: torch.Generator | None = None) -> DecodeOut:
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
        """Step by step, per POI the GRU cell, then per field one score, one choice and the loads' update.

        The step runs in NumPy: at a batch of one, a torch call costs ~5 us of overhead and a NumPy one ~1 us,
        and a step is a few dozen calls. Decoding is never differentiated (rollouts and planning run under
        ``no_grad``; PPO differentiates :meth:`_score`), so the outputs carry no gradient.
        """
        b, j, d = c_ts.shape
        device = c_ts.device
        w_ih, w_hh = self.gru.weight_ih_l0, self.gru.weight_hh_l0
        with torch.no_grad():
            # the GRU's input is [c_w, c_ts[t], previous decisions]: the first two parts' share once for all POIs
            gate_ctx = _np(nn.functional.linear(torch.cat([c_w.unsqueeze(1).expand(b, j, d), c_ts], -1),
                                                w_ih[:, :2 * d], self.gru.bias_ih_l0))  # (B, j, 3d)
            gate_prev = _np(self.start @ w_ih[:, 2 * d:].t())
            w_hh_t, b_hh = _np(w_hh.t()), _np(self.gru.bias_hh_l0)
            xy = _np(task_xy)
            heads = []
            for f in self.fields:
                loads = None
                if self.config.load_features:
                    job = jobs.get(f.name)
                    if job is not None:  # (start, seconds, overlap) of the teacher's formula
                        job = (_np(job[0]), _np(job[1]), _np(window_overlap(*job, clock[0]).tril(-1)))
                    loads = _RunningLoads(b, cands[f.name].shape[1], j, f.candidates == "robots", xy,
                                          time=self.config.time_loads, job=job, window_s=clock[0],
                                          deadline_s=clock[1], offset=f.offset)
                heads.append(_Head(self, f, keys[f.name], embeds[f.name], w_ih[:, 2 * d:], loads))
            h = _np(h[0])
        choose = _Chooser(greedy, generator, device)
        picks: list[list[np.ndarray]] = [[] for _ in heads]
        logps: list[list[np.ndarray]] = [[] for _ in heads]
        gate = np.broadcast_to(gate_prev, (b, 3 * d))
        for t in range(j):
            gi, gh = gate_ctx[:, t] + gate, h @ w_hh_t + b_hh  # nn.GRU's cell, its weights
            rz = _sigmoid(gi[:, :2 * d] + gh[:, :2 * d])
            new = np.tanh(gi[:, 2 * d:] + rz[:, :d] * gh[:, 2 * d:])
            h = (h - new) * rz[:, d:] + new
            q = h
            for m, head in enumerate(heads):
                logp_all = head.logp(t, q)
                a = choose(logp_all)
                e, share = head.chosen(t, a)
                picks[m].append(a)
                logps[m].append(logp_all)
                gate = share if m == 0 else gate + share
                q = q + e
        actions, lp, ent = {}, [], []
        for f, a, logp_all in zip(self.fields, picks, logps):
            actions[f.name] = torch.from_numpy(np.stack(a, 1)).to(device)
            logp_all = torch.from_numpy(np.stack(logp_all, 1)).to(device)  # (B, j, n)
            lp.append(logp_all.gather(-1, actions[f.name].unsqueeze(-1)).squeeze(-1))
            ent.append(-(logp_all.exp() * logp_all).sum(-1))
        return DecodeOut(actions, torch.stack(lp, -1), torch.stack(ent, -1))


def _take(t: torch.Tensor, order: torch.Tensor) -> torch.Tensor:
    """Rows of the POI dimension in ``order``. Shapes: t (B, j, ...), order (B, j) -> (B, j, ...)."""
    index = order.view(*order.shape, *([1] * (t.dim() - 2))).expand_as(t)
    return t.gather(1, index)
