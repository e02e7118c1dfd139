"""RA, the paper's baseline: every decision field of every task uniformly at random."""

from __future__ import annotations

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.domain.scenario import Scenario


def random_choice(scenario: Scenario, context: Context, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Index arrays (the IndexedPlan convention), each field uniform over its candidates."""
    j = len(context.tasks)
    out = {}
    for f in scenario.decision_fields:
        n = len(getattr(context, f.candidates)) + f.offset
        out[f.name] = rng.integers(0, n, size=j)
    return out


def random_plan(scenario: Scenario, context: Context, *, seed: int = 0, budget: int | None = None) -> Plan:
    """A uniformly random plan with default routes; ``budget`` is unused (RA makes one plan)."""
    del budget
    return scenario.plan_from_indices(context, random_choice(scenario, context, np.random.default_rng(seed)))
