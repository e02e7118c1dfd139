"""Using a trained policy: ``load_policy(path).assign(context)`` gives a plan in milliseconds."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.errors import ArgumentError
from aehrl_core.models.batch import ContextBatch
from aehrl_core.train import checkpoint as ck


class TrainedPolicy:
    """A checkpoint's policy with its scenario. Decoding is greedy unless ``samples`` asks for best-of-N."""

    def __init__(self, policy, scenario, meta: dict[str, Any], path: Path) -> None:
        self.policy, self.scenario, self.meta, self.path = policy.eval(), scenario, meta, path

    @property
    def name(self) -> str:
        return self.meta["model"]

    def _choices(self, contexts: Sequence[Context], samples: int, seed: int) -> list[dict[str, np.ndarray]]:
        batch = ContextBatch.from_contexts(self.scenario, contexts)
        with torch.no_grad():
            greedy = self.policy.choices(self.policy(batch, greedy=True).actions)
            if samples <= 1:
                return greedy
            gen = torch.Generator().manual_seed(seed)
            drawn = self.policy.choices(self.policy(batch.repeat(samples - 1), generator=gen).actions)
        best = []
        for n, context in enumerate(contexts):
            compiled = self.scenario.compile(context)
            options = [greedy[n]] + drawn[n * (samples - 1):(n + 1) * (samples - 1)]
            scores = [self.scenario.expected(compiled, c)[0] for c in options]
            best.append(options[int(np.argmax(scores))])
        return best

    def assign_many(self, contexts: Sequence[Context], *, samples: int = 1, seed: int = 0) -> list[Plan]:
        """Plans for several contexts of one team size, decoded as one batch.

        Raises :class:`ArgumentError` (a ``ValueError``) for ``samples`` below 1 or a negative ``seed``.
        """
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ArgumentError(f"samples must be at least 1, got {samples!r}")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ArgumentError(f"seed must be a non-negative integer, got {seed!r}")
        contexts = list(contexts)
        return [self.scenario.plan_from_indices(c, ch) for c, ch in zip(contexts, self._choices(contexts, samples, seed))]

    def assign(self, context: Any, *, samples: int = 1, seed: int = 0) -> Plan:
        """The plan for one context (path, dict or model): greedy, or the best of ``samples`` (greedy included)."""
        from aehrl_core.api import load_context

        return self.assign_many([load_context(context, scenario=self.scenario)], samples=samples, seed=seed)[0]

    def attention(self, context: Context) -> dict[str, dict[str, torch.Tensor]]:
        """Greedy decoding's attention weights: ``{option: {attribute: (H, n_a, F)}}``."""
        batch = ContextBatch.from_contexts(self.scenario, [context])
        with torch.no_grad():
            out = self.policy(batch, greedy=True, return_attention=True)
        return {o: {a: w[0] for a, w in att.items()} for o, att in (out.attention or {}).items()}


def load_policy(path: str | Path, *, scenario: Any = None) -> TrainedPolicy:
    """Load ``OUT/`` (or ``OUT/model.pt``) written by ``aehrl train``; weights load with ``weights_only=True``."""
    from aehrl_core.api import load_scenario
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.models.hierarchy import HierarchicalPolicy
    from aehrl_core.plugins import default_plugins

    path = Path(path)
    directory = path.parent if path.suffix == ".pt" else path
    meta = ck.load_meta(directory)
    plugins = default_plugins()
    hierarchy = load_hierarchy(meta["hierarchy"], plugins=plugins)
    if scenario is None:
        cls = plugins.scenarios.get(meta["scenario"]["type"])
        scenario = load_scenario(cls.Config.model_validate(meta["scenario"]), plugins=plugins)
    else:
        scenario = load_scenario(scenario, plugins=plugins)
    weights = ck.load_tensors(directory / ck.WEIGHTS)
    policy = HierarchicalPolicy(hierarchy, scenario, plugins)
    ck.check_fits(weights, policy.state_dict(), directory / ck.WEIGHTS, meta["model"])
    policy.load_state_dict(weights)
    return TrainedPolicy(policy, scenario, meta, directory)
