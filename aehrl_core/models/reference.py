"""A hierarchy's reference plan (docs/model.md §6.7): a registered baseline's plan per context and its exact outcome.

The reference acts as an option above the first: its decisions and the scenario's outcome rows of it
(:class:`~aehrl_core.domain.scenario.OutcomeHook`) enter every option's ``A_pre``, and the decoders mark its
choice. It is computed once per context -- in the simulator workers during training
(:func:`aehrl_core.train.rollout.prepare_references`) -- and carried by the
:class:`~aehrl_core.models.batch.ContextBatch`. This module stays free of torch: the workers import it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import CompiledContext, OutcomeHook, Scenario

Choice = dict[str, np.ndarray]


@dataclass(frozen=True)
class Reference:
    """One context's reference: its plan as index arrays, its outcome rows (None without the hook), its score."""

    choice: Choice
    outcome: dict[str, np.ndarray] | None
    score: float


def baseline_choice(scenario: Scenario, context: Context, name: str, *, seed: int = 0) -> Choice:
    """The registered baseline ``name``'s plan for ``context`` as index arrays."""
    plan = scenario.plugins.baselines.get(name)(scenario, context, seed=seed)
    return {f: np.asarray(a, dtype=np.int64) for f, a in scenario.check(plan, context).choice.items()}


def describe(scenario: Scenario, context: Context, choice: Choice,
             compiled: CompiledContext | None = None) -> Reference:
    """``choice`` as a reference: its outcome rows where the scenario has the hook, and its expected score."""
    compiled = compiled if compiled is not None else scenario.compile(context)
    outcome = scenario.outcome(compiled, choice) if isinstance(scenario, OutcomeHook) else None
    return Reference({f: np.asarray(a, dtype=np.int64) for f, a in choice.items()}, outcome,
                     scenario.expected(compiled, choice).score)


def reference_for(scenario: Scenario, context: Context, name: str,
                  compiled: CompiledContext | None = None) -> Reference:
    """The baseline ``name``'s plan for ``context``, described (:func:`describe`)."""
    return describe(scenario, context, baseline_choice(scenario, context, name), compiled)


@dataclass(frozen=True)
class OutcomeRows:
    """Outcome rows as the action embedding reads plan-state rows. Shapes: tasks (B, j, p_t), humans, robots."""

    tasks: Any
    humans: Any
    robots: Any

    def rows(self, attribute: str) -> Any:
        return getattr(self, attribute)
