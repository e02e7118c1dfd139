"""How far from optimal: the scenario's optional upper bound on a context's score.

A scenario may offer ``upper_bound(context) -> float | None``
(:class:`~aehrl_core.domain.scenario.UpperBoundHook`): no plan's expected score on the
context exceeds it (docs/hooks.md). The engine reads it through :func:`upper_bound`, so a scenario
without the hook -- or one that returns None -- simply reports no bound.
"""

from __future__ import annotations

from collections.abc import Sequence
from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import Scenario, UpperBoundHook


def upper_bound(scenario: Scenario, context: Context) -> float | None:
    """The scenario's bound on the expected score of any plan on ``context``; None without the hook."""
    return scenario.upper_bound(context) if isinstance(scenario, UpperBoundHook) else None


def bound_ratios(scores: Sequence[float], bounds: Sequence[float]) -> list[float]:
    """Score / bound per context, leaving out contexts whose bound is not positive (no plan scores there)."""
    return [s / b for s, b in zip(scores, bounds) if b > 0]
