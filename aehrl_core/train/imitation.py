"""Imitation warm start: the first iterations learn a search baseline's plans by teacher forcing.

PPO from a random policy spends most of a short budget finding the structure of good plans (one
expert, paced co-drivers); a search baseline finds it per context in a fraction of a second. With
``imitation.iterations: K`` the trainer's first K iterations each ask the teacher (a baseline of the
scenario's plugins, ``local_search`` at ``budget`` simulations by default) for plans of that
iteration's training contexts, keep them in a buffer, and take ``steps`` gradient steps of the
negative log-likelihood of minibatches drawn from the whole buffer (teacher forcing: the same
vectorised pass PPO's update uses; where team sizes vary, from its contexts of the iteration's size). PPO continues from there on fresh contexts. Off by default
(K = 0): the paper trains with PPO alone.

The teacher runs in the trainer's simulator workers. Its seeds and the minibatch draws come from the
trainer's streams, and the buffer is part of the trainer's state: a resumed run goes on identically.
The teacher's plans depend on the scenario, the seed and the iteration, never on the policy: with
``cache: DIR`` they are kept there (``.npz``, loaded without pickle) and every later run of the same
seed, whatever its model, reads them instead of searching again.

Two variants of the teacher, off by default (docs/training.md measured both: no gain): ``prune``
takes out of its plans the decisions that earn nothing (:func:`pruned`), and ``polish_from: K`` has the
scenario's improver (:class:`~aehrl_core.domain.scenario.ImproverHook`) search from the policy's own best plan
from iteration K on (expert iteration; never cached, since those plans depend on the policy).
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from aehrl_core.domain.scenario import Scenario, improver
from aehrl_core.files import atomic_write
from aehrl_core.models.batch import ContextBatch, by_size, team_size
from aehrl_core.train import rollout
from aehrl_core.train.config import ImitationConfig
from aehrl_core.train.rollout import ContextKey, Job

#: what asks for the scenario's improver here, as its refusal names it
TEACHER_FROM_A_START = "imitation.polish_from (a teacher that starts from the policy's plans)"

#: ``(context key, baseline, budget, seed, start)``: one plan asked of the teacher; ``start`` (index
#: arrays or None) is the only plan its search may start from (the scenario's improver's, not the baseline's)
TeacherJob = tuple[ContextKey, str, int | None, int, dict[str, np.ndarray] | None]


def teach(scenario: Scenario, jobs: Sequence[TeacherJob], prune: bool = False) -> list[dict[str, np.ndarray]]:
    """The teacher's plan of each job as the simulator's index arrays (``prune``: see :func:`pruned`): the baseline's,
    or where the job has a start the scenario's improver's from it alone."""
    out = []
    for key, name, budget, seed, start in jobs:
        context = scenario.context(*key)
        if start is None:
            choice = scenario.check(scenario.plugins.baselines.get(name)(scenario, context, seed=seed, budget=budget),
                                    context).choice
        else:
            choice = improver(scenario, TEACHER_FROM_A_START).improve(context, [start], seed=seed, budget=budget)
        out.append(pruned(scenario, scenario.compile(context), choice) if prune else choice)
    return out


def pruned(scenario, compiled, choice: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``choice`` with each entity-valued decision of a token field (in field, then task order) set to the token
    (index 0) where the plan so changed scores at least as much: one simulation per such decision."""
    out = {f: np.array(a, dtype=np.int64) for f, a in choice.items()}
    score = scenario.expected(compiled, out).score
    for field in scenario.decision_fields:
        if field.token is None:
            continue
        values = out[field.name]
        for t in np.flatnonzero(values != 0):
            old, values[t] = values[t], 0
            s = scenario.expected(compiled, out).score
            if s >= score:
                score = s
            else:
                values[t] = old
    return out


def _save(path: str, arrays: dict[str, np.ndarray]) -> None:
    with open(path, "wb") as fh:  # a file object: given a name, numpy would add ".npz" to it
        np.savez(fh, **arrays)


def _teach_in_worker(jobs, prune: bool = False):
    return teach(rollout.worker_scenario(), jobs, prune)


class Imitation:
    """The warm start's buffer and steps; :meth:`iteration` is one trainer iteration of it."""

    def __init__(self, config: ImitationConfig, seed: int, scenario: Scenario) -> None:
        if config.polish_from is not None:  # refused before the run starts
            improver(scenario, TEACHER_FROM_A_START)
        self.config = config
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 0x1417]))
        self.indices: list[int] = []  #: training-stream indices of the buffered contexts
        self.sizes: list[tuple[int, int, int]] = []  #: their team sizes (rebuilt after a resume)
        self.choices: dict[str, list[np.ndarray]] = {}
        #: per team size, the tensors of the buffered contexts of that size, in buffer order (rebuilt after a resume)
        self._features: dict[tuple[int, int, int], ContextBatch] | None = None

    def iteration(self, trainer, keys: list[ContextKey], contexts: list) -> dict[str, float]:
        cfg, policy = self.config, trainer.policy
        t0 = time.perf_counter()
        seeds = self.rng.integers(0, 2**31, len(keys)).tolist()
        fresh = trainer.batch(keys, contexts)  # with a reference model, its reference plans too
        polish = cfg.polish_from is not None and trainer.iterations_done >= cfg.polish_from
        starts, start_score = self._own_best(trainer, keys, fresh) if polish else ([None] * len(keys), None)
        jobs = [(k, cfg.teacher, cfg.budget, s, st) for k, s, st in zip(keys, seeds, starts)]
        taught = self._taught(trainer, jobs)
        teacher = [job[0] for job in trainer.scorer.score([Job(k, [c]) for k, c in zip(keys, taught)])]
        if self._features is None:  # a resumed buffer: its contexts regenerated once
            buffered = [("train", trainer.seed, i) for i in self.indices]
            again = [trainer.scenario.context(*k) for k in buffered]
            self.sizes = [team_size(c) for c in again]
            self._features = {self.sizes[g[0]]: trainer.batch([buffered[n] for n in g], [again[n] for n in g])
                              for g in by_size(again)}
        size = team_size(contexts[0])  # every context of an iteration has one size
        self._features[size] = ContextBatch.cat([self._features[size], fresh]) if size in self._features else fresh
        self.indices += [k[2] for k in keys]
        self.sizes += [size] * len(keys)
        for choice in taught:
            for f, a in choice.items():
                self.choices.setdefault(f, []).append(np.asarray(a, dtype=np.int64))
        t1 = time.perf_counter()
        # the policy's own sampled plans on the same contexts: how far it still is from the teacher
        policy.eval()
        with torch.no_grad():
            roll = policy(fresh.to(trainer.device), generator=trainer.generator)
        own = [job[0] for job in trainer.scorer.score(
            [Job(k, [c]) for k, c in zip(keys, policy.choices(roll.actions))])]
        t2 = time.perf_counter()
        policy.train()
        nll = 0.0
        same = [n for n, s in enumerate(self.sizes) if s == size]  # minibatches of this iteration's size
        for _ in range(cfg.steps):
            rows = self.rng.choice(len(same), size=min(cfg.minibatch, len(same)), replace=False)
            step_batch = self._features[size].index(torch.as_tensor(rows))
            actions = {f: torch.as_tensor(np.stack([v[same[r]] for r in rows]), device=trainer.device)
                       for f, v in self.choices.items()}
            out = policy(step_batch.to(trainer.device), actions)
            j = step_batch.tasks.shape[1]
            loss = -sum(lp.sum((1, 2)) for lp in out.logp).mean() / j
            trainer.gradient_step(loss)
            nll += float(loss.detach()) / cfg.steps
        t3 = time.perf_counter()
        return {"train/score_mean": float(np.mean([r.score for r in own])),
                "train/makespan_mean": float(np.mean([r.makespan for r in own])),
                "imitation/teacher_score_mean": float(np.mean([r.score for r in teacher])),
                **({"imitation/start_score_mean": start_score} if polish else {}),
                "imitation/nll_per_poi": nll, "imitation/buffer": float(len(self.indices)),
                "time/teacher_s": t1 - t0, "time/rollout_s": t2 - t1, "time/update_s": t3 - t2}

    def _own_best(self, trainer, keys: list[ContextKey], fresh: ContextBatch) -> tuple[list[dict[str, np.ndarray]],
                                                                                       float]:
        """Per context, the policy's best plan by the simulator (its greedy plan or one of ``polish_samples - 1``
        sampled ones; the greedy plan wins ties), and the mean score of these plans."""
        policy, n = trainer.policy, self.config.polish_samples
        policy.eval()
        with torch.no_grad():
            greedy = policy.choices(policy(fresh.to(trainer.device), greedy=True).actions)
            drawn = policy.choices(policy(fresh.repeat(n - 1).to(trainer.device), generator=trainer.generator)
                                   .actions) if n > 1 else []
        plans = [[greedy[c]] + drawn[c * (n - 1):(c + 1) * (n - 1)] for c in range(len(keys))]
        scored = trainer.scorer.score([Job(k, p) for k, p in zip(keys, plans)])
        best = [int(np.argmax([r.score for r in s])) for s in scored]
        return [p[b] for p, b in zip(plans, best)], float(np.mean([s[b].score for s, b in zip(scored, best)]))

    def _taught(self, trainer, jobs: list[TeacherJob]) -> list[dict[str, np.ndarray]]:
        """The teacher's plans of ``jobs``: from the cache when it has them, else searched (and cached).
        Plans searched from the policy's own depend on the policy and are never cached."""
        def search() -> list[dict[str, np.ndarray]]:
            prune = self.config.prune
            return trainer.scorer.map(functools.partial(_teach_in_worker, prune=prune), jobs,
                                      local=lambda chunk: teach(trainer.scenario, chunk, prune))

        if self.config.cache is None or any(job[4] is not None for job in jobs):
            return search()
        what = json.dumps([trainer.scenario.config.model_dump(mode="json"), [job[:4] for job in jobs],
                           trainer.scenario.plugins.distributions()] + (["pruned"] if self.config.prune else []),
                          sort_keys=True)
        path = Path(self.config.cache) / f"teacher-{hashlib.sha256(what.encode()).hexdigest()[:32]}.npz"
        if path.is_file():
            with np.load(path, allow_pickle=False) as saved:
                return [{f: saved[f][n] for f in saved.files} for n in range(len(jobs))]
        taught = search()
        atomic_write(path, lambda tmp: _save(tmp, {f: np.stack([t[f] for t in taught]) for f in taught[0]}))
        return taught

    # -- state ------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"indices": torch.tensor(self.indices, dtype=torch.int64),
                "choices": {f: _saved(v) for f, v in self.choices.items()},
                "rng": json.dumps(self.rng.bit_generator.state)}

    def load_state_dict(self, state: dict) -> None:
        self.indices = [int(i) for i in state["indices"]]
        self.choices = {f: [np.asarray(row) for row in v] for f, v in state["choices"].items()}
        self.rng.bit_generator.state = json.loads(state["rng"])
        self._features = None  # the loaded buffer's tensors are built at the next iteration


def _saved(rows: list[np.ndarray]) -> torch.Tensor | list[torch.Tensor]:
    """A buffered field's plans for a checkpoint: one ``(n, j)`` tensor, or one tensor per plan where ``j`` varies."""
    if len({r.shape for r in rows}) == 1:
        return torch.from_numpy(np.stack(rows))
    return [torch.from_numpy(r) for r in rows]

