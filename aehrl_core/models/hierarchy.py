"""The policy over options: runs a hierarchy's options in order, building each HCA's ``A_pre`` from
the decisions of the options it names as predecessors (docs/model.md §6).

Each option owns its recurrent embedding, its encoder, its intra-option policy and its value head
on ``c_w``. The returned :class:`PolicyOut` carries what PPO needs: per-option log-probabilities and
entropies per decision, and per-option values.

When the scenario has a plan-state hook (docs/model.md §6.6) and the hierarchy is not ``paper: true``, an
option with predecessors gets the plan-state of every decision above it (in ``A_pre`` and in its
decoder's running loads); an option without predecessors (the first one, AtHRL's, HRL's, AtRL's)
gets only what the context alone implies (its decoder's job estimates): it stays blind to upper
decisions. Plan-states are inputs, not learned: a rollout returns them for PPO's update to reuse.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np
import torch
from torch import nn

from aehrl_core.config.hierarchy import HierarchyConfig
from aehrl_core.config.parts import resolve
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.domain.scenario import OutcomeHook, PlanStateHook, Scenario
from aehrl_core.errors import ConfigError
from aehrl_core.models.action_embedding import ActionEmbedding
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.embedding import EMBEDDINGS
from aehrl_core.models.encoders import EncoderOut
from aehrl_core.models.reference import OutcomeRows, Reference, reference_for
from aehrl_core.models.plan_state import PlanState
from aehrl_core.models.policies.protocol import Capabilities, IntraOptionPolicy, ProposingPolicy
from aehrl_core.models.shapes import check
from aehrl_core.plugins import Plugins


@dataclass
class PolicyOut:
    """Shapes: actions[field] (B, j); logp[n], entropy[n] (B, j, fields of option n); values (B, n_options);
    attention[option][attribute] (B, H, n_a, F) when asked for."""

    actions: dict[str, torch.Tensor]
    logp: list[torch.Tensor]
    entropy: list[torch.Tensor]
    values: torch.Tensor
    attention: dict[str, dict[str, torch.Tensor]] | None = None
    plans: list[PlanState | None] | None = None  #: per option, the plan-state it saw (reused by PPO's update)


class Option(nn.Module):
    """One option: embedding -> (A_pre) -> encoder -> intra-option policy, plus its value head."""

    def __init__(self, name, fields, predecessor_fields, embedding, encoder, policy: IntraOptionPolicy, d: int, *,
                 plan_dims: dict[str, int] | None, paper: bool, reference_fields=None,
                 outcome_dims: dict[str, int] | None = None) -> None:
        super().__init__()
        self.name, self.fields, self.predecessor_fields = name, fields, predecessor_fields
        self.embedding, self.encoder, self.policy = embedding, encoder, policy
        self.action = ActionEmbedding(predecessor_fields, d, plan_dims=plan_dims, paper=paper) \
            if predecessor_fields else None
        #: the reference plan as the option above the first (docs/model.md §6.7): its decisions and outcome, in A_pre
        self.reference = ActionEmbedding(reference_fields, d, plan_dims=outcome_dims) if reference_fields else None
        self.sees_plan = self.action is not None and bool(plan_dims)
        self.capabilities = Capabilities.of(policy)
        self.value = nn.Sequential(nn.Linear(d, d), nn.Tanh(), nn.Linear(d, 1))

    @property
    def proposer(self) -> ProposingPolicy:
        """The policy of an option whose policy declares ``proposes``, as the :class:`ProposingPolicy` the hierarchy
        checked it to be when it was built."""
        assert self.capabilities.proposes, self.name
        return cast(ProposingPolicy, self.policy)

    def encode(self, rows: ContextBatch, decisions: Mapping[str, torch.Tensor], plan: PlanState | None, *,
               return_attention: bool = False) -> EncoderOut:
        """Shapes: rows (B) -> EncoderOut: the embedding, then ``A_pre`` (the predecessors' ``decisions`` with the
        ``plan``-state, then the reference plan of ``rows``) and the encoder."""
        x = self.embedding(rows)
        a_pre = None
        if self.action is not None:
            a_pre = self.action(x, {f.name: decisions[f.name] for f in self.predecessor_fields},
                                plan if self.sees_plan else None)
        if self.reference is not None:
            ref = self.reference(x, rows.reference, OutcomeRows(**rows.outcome) if rows.outcome else None)
            a_pre = ref if a_pre is None else a_pre + ref
        return self.encoder(x, a_pre, return_attention=return_attention)


class HierarchicalPolicy(nn.Module):
    """Shapes: ContextBatch (B contexts of one team size) -> PolicyOut."""

    def __init__(self, config: HierarchyConfig, scenario: Scenario, plugins: Plugins) -> None:
        super().__init__()
        self.config = config
        self.scenario = scenario
        d = config.embedding.d
        by_name = {f.name: f for f in scenario.decision_fields}
        dims = scenario.feature_dims()
        self.plan_hook = scenario.plan_state if isinstance(scenario, PlanStateHook) and not config.paper else None
        plan_dims = scenario.plan_state_dims() if self.plan_hook is not None else None
        reference_fields = list(scenario.decision_fields) if config.reference else None
        outcome_dims = scenario.outcome_dims() if config.reference and isinstance(scenario, OutcomeHook) else None
        embedding = EMBEDDINGS[config.embedding.type]
        options, owner = [], {}
        for n, opt in enumerate(config.options):
            enc_cls, enc_cfg = resolve(opt.encoder, plugins.encoders, ("options", n, "encoder"))
            pol_cls, pol_cfg = resolve(opt.policy, plugins.policies, ("options", n, "policy"))
            if config.paper:  # the paper's network exactly: every extension off
                enc_cfg, pol_cfg = _paper(enc_cfg, pre_norm=False, action_keys=False, tied_init=None), \
                    _paper(pol_cfg, time_loads=False, order="context")
            fields = [by_name[f] for f in opt.fields]
            preds = [by_name[f] for p in opt.predecessors for f in config.options[owner[p]].fields]
            emb, enc, policy = embedding(dims, d), enc_cls(d, enc_cfg), pol_cls(d, fields, pol_cfg)  # in this order
            if Capabilities.of(policy).proposes and not isinstance(policy, ProposingPolicy):
                raise ConfigError(f"policy '{opt.policy.type}' declares `proposes` but has no "
                                  f"proposal(c, c_w, reference) (ProposingPolicy, docs/hooks.md); {config.name} "
                                  "cannot be built", key=f"options[{n}].policy.type")
            options.append(Option(opt.name, fields, preds, emb, enc, policy, d,
                                  plan_dims=plan_dims if config.plan_state else None, paper=config.paper,
                                  reference_fields=reference_fields, outcome_dims=outcome_dims))
            owner[opt.name] = n
        self.options = nn.ModuleList(options)

    @property
    def has_reference(self) -> bool:
        """Whether every context is decoded against its reference plan: the plan of ``config.reference``, a
        registered baseline (a whole-plan model)."""
        return self.config.reference is not None

    @property
    def option_names(self) -> list[str]:
        return [o.name for o in self.options]

    def _plan_state(self, batch: ContextBatch, decisions: dict[str, torch.Tensor],
                    previous: PlanState | None = None) -> PlanState | None:
        if self.plan_hook is None or not batch.plan_inputs:
            return None
        with torch.no_grad():
            return self.plan_hook(batch.plan_inputs, dict(decisions), previous)

    def forward(self, batch: ContextBatch, actions: dict[str, torch.Tensor] | None = None, *, repeat: int = 1,
                greedy: bool | torch.Tensor = False, generator: torch.Generator | None = None,
                return_attention: bool = False, plans: list[PlanState | None] | None = None) -> PolicyOut:
        """Decode (or, given ``actions``, score) a batch; ``plans`` are a rollout's plan-states, reused.

        ``repeat``: every context ``repeat`` times in a row (``b0 b0 b1 b1 ...``, as ``batch.repeat``) for several
        plans per context; an option that sees no earlier decision encodes each context once for all of them.
        ``greedy`` may be a (B * repeat,) row mask where every option's policy declares ``mixed_greedy``.
        """
        decisions: dict[str, torch.Tensor] = {}
        logps, ents, values, attention, seen = [], [], [], {}, []
        if self.has_reference and not batch.reference:
            raise ValueError(f"{self.config.name} plans against a reference plan ({self.config.reference}): build its "
                             "batch with policy.batch(contexts)")
        full = batch.repeat(repeat) if repeat > 1 else batch
        blind = last = None
        for n, option in enumerate(self.options):
            can = option.capabilities
            shared = repeat > 1 and option.action is None  # its tokens depend on the context alone
            own = batch if shared else full
            if plans is not None:
                plan = plans[n]
            elif option.sees_plan:
                plan = last = self._plan_state(full, decisions, last)
            elif not can.reads_plan:
                plan = None
            else:  # what the context alone implies, the same for every blind option
                blind = blind if blind is not None else self._plan_state(full, {})
                plan = blind
            seen.append(plan)
            enc = option.encode(own, decisions, plan, return_attention=return_attention)
            per_plan = _repeated(enc, repeat) if shared else enc
            once = shared and can.shares_repeats  # the policy decodes each context `repeat` times itself
            rows, tokens = (own, enc) if once else (full, per_plan)
            declared = {"reference": rows.reference} if can.reads_reference and self.has_reference else {}
            if once:
                declared["repeat"] = repeat
            out = option.policy(tokens.c, tokens.c_w, rows.task_xy,
                                {f.name: actions[f.name] for f in option.fields} if actions is not None else None,
                                plan=plan, greedy=greedy, generator=generator, **declared)
            decisions.update(out.actions)
            logps.append(out.logp)
            ents.append(out.entropy)
            values.append(check(option.value(per_plan.c_w).squeeze(-1), full.size, name=f"value[{option.name}]"))
            if return_attention and per_plan.attention is not None:
                attention[option.name] = per_plan.attention
        return PolicyOut(decisions, logps, ents, torch.stack(values, dim=1), attention if return_attention else None,
                         seen)

    @property
    def proposes(self) -> bool:
        """Whether :meth:`proposals` can read a plan: a whole-plan model whose every option proposes and sees no
        earlier option's decisions (its proposal then depends on the context and the reference alone)."""
        return self.has_reference and all(o.capabilities.proposes and o.action is None for o in self.options)

    def proposals(self, batch: ContextBatch) -> dict[str, torch.Tensor]:
        """Shapes: -> {field: (B, j, n)}: per POI, how much the policy prefers each candidate over the batch's
        reference plan's choice there (0 on that choice), every field of every option, for a search that the
        policy guides (aehrl_core/planning/search.py)."""
        if not self.proposes:
            raise ValueError(f"{self.config.name} does not propose changes to a plan: it needs a reference and a "
                             "policy that declares `proposes` in every option, none of them reading another's decisions")
        out: dict[str, torch.Tensor] = {}
        for option in self.options:  # none sees another's decisions: A_pre is the reference alone
            enc = option.encode(batch, {}, None)
            out.update(option.proposer.proposal(enc.c, enc.c_w, batch.reference))
        return out

    def batch(self, contexts: Sequence[Context], references: Sequence[Reference] | None = None) -> ContextBatch:
        """The batch this policy decodes ``contexts`` from: with a reference, each context's ``references``
        entry (computed here from the hierarchy's baseline where not given)."""
        batch = ContextBatch.from_contexts(self.scenario, contexts)
        if not self.has_reference:
            return batch
        if references is None:
            references = [reference_for(self.scenario, c, self.config.reference) for c in contexts]
        outcomes = [r.outcome for r in references] if references[0].outcome is not None else None
        return batch.with_reference([r.choice for r in references], outcomes)

    def plans(self, contexts: Sequence[Context], actions: dict[str, torch.Tensor]) -> list[Plan]:
        """Plans in the format of docs/model.md §3 for the decoded ``actions``."""
        arrays = {f: a.cpu().numpy() for f, a in actions.items()}
        return [self.scenario.plan_from_indices(ctx, {f: arrays[f][n] for f in arrays})
                for n, ctx in enumerate(contexts)]

    def choices(self, actions: dict[str, torch.Tensor]) -> list[dict[str, np.ndarray]]:
        """Per context, the index arrays the scenario's fast simulator takes."""
        arrays = {f: a.cpu().numpy() for f, a in actions.items()}
        return [{f: arrays[f][n] for f in arrays} for n in range(next(iter(arrays.values())).shape[0])]


def _repeated(enc: EncoderOut, repeat: int) -> EncoderOut:
    """Each context's tokens ``repeat`` times in a row. Shapes: c[a] (B, n_a, d) -> (B * repeat, n_a, d)."""
    return EncoderOut({a: t.repeat_interleave(repeat, 0) for a, t in enc.c.items()},
                      enc.c_w.repeat_interleave(repeat, 0),
                      {a: t.repeat_interleave(repeat, 0) for a, t in enc.attention.items()}
                      if enc.attention is not None else None)


def _paper(config, **off):
    """``config`` with the extensions it has switched off (a plugin's config may have none of them)."""
    if config is None:
        return None
    return config.model_copy(update={k: v for k, v in off.items() if k in type(config).model_fields})


def build_policy(config: HierarchyConfig, scenario: Scenario, plugins: Plugins, *, seed: int) -> HierarchicalPolicy:
    """A freshly initialised policy; the weights depend on ``seed`` only (the global RNG is restored)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return HierarchicalPolicy(config, scenario, plugins)
