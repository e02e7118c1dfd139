"""PPO for the one-step hierarchical episode (docs/model.md §6.5): one :meth:`PPOTrainer.iteration` at a time.

Per iteration: ``batch_contexts`` fresh contexts from the training stream, ``samples_per_context``
plans sampled for each, every plan scored by the simulator, every option rewarded with the plan's
score. Advantages come from the per-option value heads (the paper) or the shared per-context mean
of the N plans; then ``epochs`` passes of shuffled minibatches of the clipped surrogate, entropy
bonus and value loss, with gradient clipping and a learning-rate schedule.

With ``lookahead`` (the default) both cores stay busy: an iteration samples the *next* iteration's plans and
hands them to the simulator workers before it learns from its own, so the workers simulate while this process
updates the policy (IMPALA's and Sample Factory's one-step policy lag: the next plans come from the policy before
this update, and PPO's ratio to the policy that sampled them corrects for it). The schedule is fixed, never a race:
the iteration before a validation does not look ahead (a checkpoint then holds no plans in flight), and a snapshot
between validations saves the plans in flight, which a resumed run simulates again; the same seed gives the same
curve. With a reference and a context pool, the reference plans of the batch after next are computed in the
workers meanwhile too.

Seeds are threaded: one ``SeedSequence(seed)`` spawns the sampling ``torch.Generator``, the numpy
minibatch shuffler, the sampled-reward seeds and the team-size draws; contexts are ``("train", seed, n)`` of
the stream.

Which contexts an iteration trains on, one team size a batch, is ``contexts.py``'s; validation contexts of
several sizes are scored one size at a time. The iteration's plans, sampled and then scored, are ``plans.py``'s
records.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
import torch

from aehrl_core.domain.scenario import Scenario
from aehrl_core.models.batch import ContextBatch, by_size
from aehrl_core.models.hierarchy import HierarchicalPolicy, PolicyOut
from aehrl_core.train.advantages import shared_advantages, value_advantages
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.contexts import RunContexts, cached
from aehrl_core.train.imitation import Imitation
from aehrl_core.train.plans import Rollout, Sampled
from aehrl_core.train.ppo import normalise, ppo_loss, value_loss
from aehrl_core.train.rollout import Job, Scorer


def attention_entropy(maps: dict[str, torch.Tensor]) -> float:
    """Mean entropy of an option's attention rows as a fraction of ``log F`` (1: uniform, 0: one token).
    Shapes: maps[attribute] (B, H, n_a, F)."""
    rows = torch.cat([w.reshape(-1, w.shape[-1]) for w in maps.values()])
    entropy = -(rows * rows.clamp(min=1e-12).log()).sum(-1)
    return float(entropy.mean() / math.log(rows.shape[-1]))


def _lr_factor(config: PPOConfig, iteration: int) -> float:
    frac = min(1.0, iteration / max(1, config.iterations))
    if config.lr_schedule == "constant":
        return 1.0
    if config.lr_schedule == "linear":
        return 1.0 - (1.0 - config.lr_final) * frac
    return config.lr_final + (1.0 - config.lr_final) * 0.5 * (1.0 + math.cos(math.pi * frac))


class PPOTrainer:
    """Trains a :class:`HierarchicalPolicy` in place. ``state_dict`` holds everything resume needs."""

    Config = PPOConfig

    def __init__(self, policy: HierarchicalPolicy, scenario: Scenario, config: PPOConfig, *, seed: int,
                 scorer: Scorer, device: str = "cpu") -> None:
        self.policy, self.scenario, self.config = policy, scenario, config
        self.seed, self.scorer, self.device = seed, scorer, torch.device(device)
        streams = np.random.SeedSequence(seed).spawn(4)
        self.generator = torch.Generator(device=self.device).manual_seed(int(streams[0].generate_state(1)[0]))
        self.shuffle = np.random.default_rng(streams[1])
        self.sample_seeds = np.random.default_rng(streams[2])
        self.run_contexts = RunContexts(scenario, config, seed, np.random.default_rng(streams[3]))
        self.optimizer = torch.optim.Adam(policy.parameters(), lr=config.lr)
        self.iterations_done = 0
        self._references: dict = {}  #: per context key, the hierarchy's reference plan (docs/model.md §6.7)
        self._rows: dict = {}  #: per context key of a pool, its row of the batch
        self._computing: dict = {}  #: per context key, its reference plan being computed in the workers
        self._ahead: Sampled | None = None  #: the next iteration's plans, sampled and being simulated
        self.imitation = Imitation(config.imitation, seed, scenario) if config.imitation.iterations else None

    # -- one iteration ----------------------------------------------------------------------
    def contexts(self, it: int) -> tuple[list, list]:
        """Iteration ``it``'s training keys and contexts, all of one team size (``contexts.py``)."""
        return self.run_contexts.training(it)

    def batch(self, keys, contexts) -> ContextBatch:
        """The policy's batch for these contexts; a reference plan's are computed once per context, in the workers."""
        if not self.config.context_pool:
            return self._fresh_batch(keys, contexts)
        given = dict(zip(keys, contexts))

        def rows(todo):  # a pool's contexts become tensors once
            fresh = self._fresh_batch(todo, [given[k] for k in todo])
            return [fresh.index(slice(n, n + 1)) for n in range(len(todo))]

        return ContextBatch.cat(cached(self._rows, keys, rows))

    def _fresh_batch(self, keys, contexts) -> ContextBatch:
        if not self.policy.has_reference:
            return ContextBatch.from_contexts(self.scenario, contexts)
        name = self.policy.config.reference
        refs = cached(self._references, keys, lambda todo: self._computed(todo, name))
        return self.policy.batch(contexts, refs)

    def _computed(self, keys, name: str) -> list:
        """The reference plans of ``keys``: those :meth:`_prefetch` handed to the workers, and the rest computed now."""
        todo = [k for k in keys if k not in self._computing]
        now = dict(zip(todo, self.scorer.references(todo, name))) if todo else {}
        for k in keys:
            if k in self._computing:
                pending, n = self._computing.pop(k)
                now[k] = pending.result()[n]
        return [now[k] for k in keys]

    def _prefetch(self, it: int) -> None:
        """Hand the reference plans of iteration ``it``'s pool contexts that have none yet to the workers."""
        if not (self.policy.has_reference and self.config.context_pool) or it >= self.config.iterations:
            return
        keys = [k for k in dict.fromkeys(self.contexts(it)[0]) if k not in self._rows and k not in self._computing]
        if keys:
            pending = self.scorer.references_later(keys, self.policy.config.reference)
            self._computing.update((k, (pending, n)) for n, k in enumerate(keys))

    def sample(self, it: int) -> Sampled:
        """Iteration ``it``'s plans: ``samples_per_context`` of each of its contexts from the policy as it is, handed
        to the simulator workers (reward seeds drawn here for ``reward: sampled``)."""
        n = self.config.samples_per_context
        keys, contexts = self.contexts(it)
        unique = self.batch(keys, contexts).to(self.device)
        self.policy.eval()
        with torch.no_grad():
            out = self.policy(unique, repeat=n, generator=self.generator)
        seeds = [self.sample_seeds.integers(0, 2**31, n).tolist() for _ in keys] \
            if self.config.reward == "sampled" else None
        return self._simulated(it, keys, unique, out, seeds)

    def _simulated(self, it: int, keys, unique: ContextBatch, out: PolicyOut, seeds) -> Sampled:
        n = self.config.samples_per_context
        choices = self.policy.choices(out.actions)
        jobs = [Job(k, choices[c * n:(c + 1) * n], None if seeds is None else seeds[c]) for c, k in enumerate(keys)]
        return Sampled(it, keys, unique, out, seeds, self.scorer.score_later(jobs))

    def looks_ahead(self, it: int) -> bool:
        """Whether iteration ``it`` samples the next one's plans before its update: with ``lookahead``, unless the
        next is past the end, a warm-start one, or validates after it (a checkpoint holds no plans in flight)."""
        cfg = self.config
        return cfg.lookahead and it + 1 < cfg.iterations and it + 1 >= cfg.imitation.iterations \
            and (it + 1) % cfg.validate_every != 0

    def _rewards(self, sampled: Sampled) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(reward, expected-or-sampled score, makespan) per plan, once the workers have scored them."""
        scored = [r for job in sampled.scores.result() for r in job]
        score, makespan = np.array([r.score for r in scored]), np.array([r.makespan for r in scored])
        reward = score if self.config.reward == "expected" else score / np.array([r.total for r in scored])
        return reward, score, makespan

    def iteration(self) -> dict[str, float]:
        cfg, policy = self.config, self.policy
        it = self.iterations_done
        for group in self.optimizer.param_groups:
            group["lr"] = cfg.lr * _lr_factor(cfg, it)
        t0 = time.perf_counter()
        if self.imitation is not None and it < cfg.imitation.iterations:  # the warm start
            keys, contexts = self.contexts(it)
            m = self.imitation.iteration(self, keys, contexts)
            self.iterations_done += 1
            return {**m, "lr": self.optimizer.param_groups[0]["lr"], "entropy_coef": self.entropy_coef()}
        n = cfg.samples_per_context
        sampled = self._ahead if self._ahead is not None else self.sample(it)
        self._ahead = None
        assert sampled.iteration == it, (sampled.iteration, it)
        if self.looks_ahead(it):  # the workers simulate the next plans while this process learns from these
            self._ahead = self.sample(it + 1)
            self._prefetch(it + 2)
        t1 = time.perf_counter()
        keys, unique, roll = sampled.keys, sampled.contexts, sampled.out
        reward, score, makespan = self._rewards(sampled)
        t2 = time.perf_counter()
        rewards = torch.as_tensor(reward, dtype=torch.float32, device=self.device)
        n_opt = len(policy.options)
        if cfg.baseline == "shared":
            adv = shared_advantages(rewards, n).unsqueeze(1).expand(-1, n_opt)
        else:
            adv = value_advantages(rewards, roll.values)
        if cfg.normalise_advantages:
            adv = torch.stack([normalise(adv[:, o]) for o in range(n_opt)], dim=1)
        stats = self._update(Rollout(unique, n, roll, adv.contiguous(), rewards))
        t3 = time.perf_counter()
        self.iterations_done += 1
        m = {
            "train/score_mean": float(score.mean()), "train/reward_mean": float(reward.mean()),
            "train/score_best_of_n": float(score.reshape(-1, n).max(1).mean()),
            "train/makespan_mean": float(makespan.mean()), "lr": self.optimizer.param_groups[0]["lr"],
            "entropy_coef": self.entropy_coef(),
            "time/rollout_s": t1 - t0, "time/simulate_s": t2 - t1, "time/update_s": t3 - t2,
            "throughput/contexts_per_s": cfg.batch_contexts / (t3 - t0),
            "throughput/plans_per_s": len(reward) / (t3 - t0),
        }
        if policy.has_reference:
            m.update(self._against_reference(keys, score, roll.actions, unique.reference))
        for o, option in enumerate(policy.options):
            m[f"options/{option.name}/entropy"] = float(roll.entropy[o].mean())
        m.update(stats)
        return m

    def _update(self, rollout: Rollout) -> dict[str, float]:
        """``epochs`` shuffled passes of minibatch steps (an epoch past ``target_kl`` ends them); mean losses.

        A minibatch as large as the batch is one step per epoch over every plan in order (:meth:`Rollout.rescore`).
        """
        cfg = self.config
        self.policy.train()
        sums = dict.fromkeys(("losses/policy", "losses/value", "losses/entropy", "train/kl", "train/clipfrac",
                              "time/forward_s", "time/backward_s"), 0.0)
        steps = 0
        for _ in range(cfg.epochs):
            # drawn even for one step in order: the shuffle stream, and so a resumed run, stays the same
            order = torch.as_tensor(self.shuffle.permutation(rollout.size), device=self.device)
            kls = []
            minibatches = [None] if cfg.minibatch >= rollout.size else \
                [order[start:start + cfg.minibatch] for start in range(0, rollout.size, cfg.minibatch)]
            for idx in minibatches:
                stats = self._minibatch_step(rollout, idx)
                for key, value in stats.items():
                    sums[key] += value
                kls.append(stats["train/kl"])
                steps += 1
            if cfg.target_kl is not None and np.mean(kls) > cfg.target_kl:
                break
        out = {k: v / max(1, steps) for k, v in sums.items()}
        out["time/forward_s"] *= steps
        out["time/backward_s"] *= steps
        return out

    def _minibatch_step(self, rollout: Rollout, idx: torch.Tensor | None) -> dict[str, float]:
        """One gradient step on the plans ``idx`` (None: all): its policy and value losses, its entropy, KL and clip
        fraction per option, and its times."""
        f0 = time.perf_counter()
        pol, ent, vloss, clipfrac, kl = self._losses(rollout, idx)
        loss = pol - self.entropy_coef() * ent + self.config.value_coef * vloss
        f1 = time.perf_counter()
        self.gradient_step(loss)
        f2 = time.perf_counter()
        n_opt = len(self.policy.options)
        return {"losses/policy": float(pol.detach()), "losses/value": float(vloss.detach()),
                "losses/entropy": float(ent.detach()) / n_opt, "train/kl": kl / n_opt,
                "train/clipfrac": clipfrac / n_opt, "time/forward_s": f1 - f0, "time/backward_s": f2 - f1}

    def gradient_step(self, loss: torch.Tensor) -> None:
        """One optimiser step on ``loss``, its gradient clipped to ``max_grad_norm``."""
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.policy.parameters(), self.config.max_grad_norm)
        self.optimizer.step()

    def _losses(self, rollout: Rollout, idx: torch.Tensor | None):
        """The plans ``idx`` (None: all) re-scored: ``(policy loss, entropy, value loss)`` summed over the options
        (tensors), and their clip fractions and KLs summed (floats)."""
        cfg, policy = self.config, self.policy
        new = rollout.rescore(policy, idx)
        rows = slice(None) if idx is None else idx
        pol = ent = 0.0
        clipfrac = kl = 0.0
        for o in range(len(policy.options)):
            new_lp, old_lp = new.logp[o], rollout.out.logp[o][rows]
            if cfg.ratio == "option":
                new_lp, old_lp = new_lp.sum((1, 2)), old_lp.sum((1, 2))
            loss_o, clip_o, kl_o = ppo_loss(new_lp, old_lp, rollout.advantages[rows, o], clip=cfg.clip)
            pol = pol + loss_o
            ent = ent + new.entropy[o].mean()
            clipfrac, kl = clipfrac + float(clip_o), kl + float(kl_o)
        vloss = value_loss(new.values.reshape(-1), rollout.rewards[rows].repeat_interleave(new.values.shape[1])) \
            if cfg.baseline == "value" else torch.zeros((), device=self.device)
        return pol, ent, vloss, clipfrac, kl

    def entropy_coef(self) -> float:
        """The entropy bonus of this iteration: ``entropy_coef`` decaying linearly to ``entropy_final``."""
        cfg = self.config
        if cfg.entropy_final is None:
            return cfg.entropy_coef
        frac = min(1.0, self.iterations_done / max(1, cfg.iterations - 1))
        return cfg.entropy_coef + (cfg.entropy_final - cfg.entropy_coef) * frac

    # -- validation -------------------------------------------------------------------------
    def validation_set(self) -> tuple[list, list]:
        """The fixed validation keys and contexts, covering the team sizes where they vary (``contexts.py``)."""
        return self.run_contexts.validation()

    def validate(self) -> dict[str, float]:
        """Greedy plans on the validation set (:meth:`validation_set`); over several team sizes, each size's metrics
        weighted by its number of contexts."""
        keys, contexts = self.validation_set()
        parts = [(len(group), self._validation_metrics([keys[n] for n in group], [contexts[n] for n in group]))
                 for group in by_size(contexts)]
        if len(parts) == 1:
            return parts[0][1]
        return {k: sum(n * m[k] for n, m in parts) / len(keys) for k in parts[0][1]}

    def _validation_metrics(self, keys, contexts) -> dict[str, float]:
        """The validation metrics of contexts of one team size."""
        batch = self.batch(keys, contexts).to(self.device)
        self.policy.eval()
        with torch.no_grad():
            out = self.policy(batch, greedy=True, return_attention=True)
        jobs = [Job(k, [c]) for k, c in zip(keys, self.policy.choices(out.actions))]
        scored = [job[0] for job in self.scorer.score(jobs)]
        score = np.array([r.score for r in scored])
        metrics = {"val/score_mean": float(score.mean()),
                   "val/normalised_mean": float((score / np.array([r.total for r in scored])).mean()),
                   "val/makespan_mean": float(np.mean([r.makespan for r in scored]))}
        for option, maps in (out.attention or {}).items():
            metrics[f"val/attention_entropy/{option}"] = attention_entropy(maps)
        if self.policy.has_reference:
            against = self._against_reference(keys, score, out.actions, batch.reference)
            metrics.update({k.replace("train/", "val/"): v for k, v in against.items()})
        return metrics

    def _against_reference(self, keys, score: np.ndarray, actions: dict[str, torch.Tensor],
                           reference: dict[str, torch.Tensor]) -> dict[str, float]:
        """The reference plans' mean score on these contexts, the plans' mean score over it, and
        ``changed_vs_reference``: the share of decisions (a field at a POI, over every plan) that differ from the
        reference plan's (docs/model.md §6.7).

        Shapes: score (B * N,), actions[field] (B * N, j), reference[field] (B, j).
        """
        ref = np.array([self._references[k].score for k in keys])
        per = len(score) // len(keys)
        changed = sum(int((a != reference[f].repeat_interleave(per, 0)).sum()) for f, a in actions.items())
        return {"train/reference_score_mean": float(ref.mean()),
                "train/vs_reference": float(score.mean() / ref.mean()),
                "train/changed_vs_reference": changed / sum(a.numel() for a in actions.values())}

    # -- state ------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"model": self.policy.state_dict(), "optimizer": self.optimizer.state_dict(),
                "torch_rng": self.generator.get_state(), "iteration": self.iterations_done,
                "numpy_rng": json.dumps({"shuffle": self.shuffle.bit_generator.state,
                                         "samples": self.sample_seeds.bit_generator.state}),
                **({"imitation": self.imitation.state_dict()} if self.imitation is not None else {}),
                **({"ahead": self._ahead_state()} if self._ahead is not None else {})}

    def _ahead_state(self) -> dict:
        """The plans in flight (:attr:`_ahead`): what the policy sampled and the reward seeds; a resume simulates
        them again (the scores depend on the plans and seeds alone)."""
        a = self._ahead
        return {"iteration": a.iteration, "actions": dict(a.out.actions), "logp": list(a.out.logp),
                "entropy": list(a.out.entropy), "values": a.out.values,
                **({"seeds": torch.tensor(a.seeds, dtype=torch.int64)} if a.seeds is not None else {})}

    def load_state_dict(self, state: dict) -> None:
        self.policy.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.generator.set_state(state["torch_rng"])
        self.iterations_done = int(state["iteration"])
        rngs = json.loads(state["numpy_rng"])
        self.shuffle.bit_generator.state = rngs["shuffle"]
        self.sample_seeds.bit_generator.state = rngs["samples"]
        if self.imitation is not None and "imitation" in state:
            self.imitation.load_state_dict(state["imitation"])
        self._ahead = None
        if "ahead" in state:
            a = state["ahead"]
            it = int(a["iteration"])
            keys, contexts = self.contexts(it)
            out = PolicyOut(dict(a["actions"]), list(a["logp"]), list(a["entropy"]), a["values"])
            seeds = a["seeds"].tolist() if "seeds" in a else None
            self._ahead = self._simulated(it, keys, self.batch(keys, contexts).to(self.device), out, seeds)
