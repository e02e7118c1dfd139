"""The policy over options: runs a hierarchy's options in order, building each HCA's ``A_pre`` from
the decisions of the options it names as predecessors (SPEC 6).

Each option owns its recurrent embedding, its encoder, its intra-option policy and its value head
on ``c_w``. The returned :class:`PolicyOut` carries what PPO needs: per-option log-probabilities and
entropies per decision, and per-option values.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from aehrl_core.config.hierarchy import HierarchyConfig
from aehrl_core.config.parts import resolve
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.models.action_embedding import ActionEmbedding
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.embedding import RecurrentEmbedding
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


class Option(nn.Module):
    """One option: embedding -> (A_pre) -> encoder -> intra-option policy, plus its value head."""

    def __init__(self, name, fields, predecessor_fields, embedding, encoder, policy, d: int) -> None:
        super().__init__()
        self.name, self.fields, self.predecessor_fields = name, fields, predecessor_fields
        self.embedding, self.encoder, self.policy = embedding, encoder, policy
        self.action = ActionEmbedding(predecessor_fields, d) if predecessor_fields else None
        self.value = nn.Sequential(nn.Linear(d, d), nn.Tanh(), nn.Linear(d, 1))


class HierarchicalPolicy(nn.Module):
    """Shapes: ContextBatch (B contexts of one team size) -> PolicyOut."""

    def __init__(self, config: HierarchyConfig, scenario, plugins: Plugins) -> None:
        super().__init__()
        self.config = config
        self.scenario = scenario
        d = config.embedding.d
        by_name = {f.name: f for f in scenario.decision_fields}
        dims = scenario.feature_dims()
        options, owner = [], {}
        for n, opt in enumerate(config.options):
            enc_cls, enc_cfg = resolve(opt.encoder, plugins.encoders, ("options", n, "encoder"))
            pol_cls, pol_cfg = resolve(opt.policy, plugins.policies, ("options", n, "policy"))
            fields = [by_name[f] for f in opt.fields]
            preds = [by_name[f] for p in opt.predecessors for f in config.options[owner[p]].fields]
            options.append(Option(opt.name, fields, preds, RecurrentEmbedding(dims, d), enc_cls(d, enc_cfg),
                                  pol_cls(d, fields, pol_cfg), d))
            owner[opt.name] = n
        self.options = nn.ModuleList(options)

    @property
    def option_names(self) -> list[str]:
        return [o.name for o in self.options]

    def forward(self, batch: ContextBatch, actions: dict[str, torch.Tensor] | None = None, *,
                greedy: bool = False, generator: torch.Generator | None = None,
                return_attention: bool = False) -> PolicyOut:
        decisions: dict[str, torch.Tensor] = {}
        logps, ents, values, attention = [], [], [], {}
        for option in self.options:
            x = option.embedding(batch)
            a_pre = None
            if option.action is not None:
                a_pre = option.action(x, {f.name: decisions[f.name] for f in option.predecessor_fields})
            enc = option.encoder(x, a_pre, return_attention=return_attention)
            given = {f.name: actions[f.name] for f in option.fields} if actions is not None else None
            out = option.policy(enc.c, enc.c_w, batch.task_xy, given, greedy=greedy, generator=generator)
            decisions.update(out.actions)
            logps.append(out.logp)
            ents.append(out.entropy)
            values.append(check(option.value(enc.c_w).squeeze(-1), batch.size, name=f"value[{option.name}]"))
            if return_attention and enc.attention is not None:
                attention[option.name] = enc.attention
        return PolicyOut(decisions, logps, ents, torch.stack(values, dim=1), attention if return_attention else None)

    def plans(self, contexts: Sequence[Context], actions: dict[str, torch.Tensor]) -> list[Plan]:
        """Plans in the SPEC format for the decoded ``actions``."""
        arrays = {f: a.cpu().numpy() for f, a in actions.items()}
        return [self.scenario.plan_from_indices(ctx, {f: arrays[f][n] for f in arrays})
                for n, ctx in enumerate(contexts)]

    def choices(self, actions: dict[str, torch.Tensor]) -> list[dict[str, np.ndarray]]:
        """Per context, the index arrays the scenario's fast simulator takes."""
        arrays = {f: a.cpu().numpy() for f, a in actions.items()}
        return [{f: arrays[f][n] for f in arrays} for n in range(next(iter(arrays.values())).shape[0])]


def build_policy(config: HierarchyConfig, scenario, plugins: Plugins, *, seed: int) -> HierarchicalPolicy:
    """A freshly initialised policy; the weights depend on ``seed`` only (the global RNG is restored)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return HierarchicalPolicy(config, scenario, plugins)
