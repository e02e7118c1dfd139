"""The Python API: everything the command line does, as functions.

>>> import aehrl_core as ae
>>> scenario = ae.load_scenario("setting_a")
>>> context = scenario.context("evaluation", seed=0, index=0)
>>> plan = ae.baseline("random", context, scenario=scenario, seed=1)
>>> ae.simulate(context, plan, scenario=scenario).expected  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from aehrl_core.config.inputs import load_context, load_plan
from aehrl_core.config.scenario import load_scenario, scenario_path
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.domain.result import SimulationResult
from aehrl_core.domain.scenario import ScenarioLike
from aehrl_core.domain.streams import SPLITS
from aehrl_core.errors import ArgumentError
from aehrl_core.files import dump_data
from aehrl_core.plugins import nearest

__all__ = ["baseline", "dump_data", "generate", "load_context", "load_plan", "load_scenario", "scenario_path",
           "simulate"]


def _non_negative(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ArgumentError(f"{name} must be a non-negative integer, got {value!r}")


def _at_least_one(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ArgumentError(f"{name} must be at least 1, got {value!r}")


def simulate(context: Any, plan: Any, *, scenario: ScenarioLike = None, fidelity: str | None = None,
             seed: int | None = None) -> SimulationResult:
    """Simulate ``plan`` on ``context`` (either may be a path, a dict or a model).

    Raises :class:`ArgumentError` (a ``ValueError``) for a negative ``seed`` or a ``fidelity`` the scenario
    does not offer (``scenario.fidelities``).
    """
    if seed is not None:
        _non_negative("seed", seed)
    scenario = load_scenario(scenario)
    if fidelity is not None and fidelity not in scenario.fidelities:
        raise ArgumentError(f"unknown fidelity '{fidelity}'{nearest(str(fidelity), list(scenario.fidelities))} "
                            f"(known: {', '.join(scenario.fidelities)})")
    context = load_context(context, scenario=scenario)
    _, indexed = load_plan(plan, context, scenario=scenario)
    return scenario.simulate(context, indexed, fidelity=fidelity, seed=seed)


def baseline(name: str, context: Any, *, scenario: ScenarioLike = None, seed: int = 0,
             budget: int | None = None) -> Plan:
    """A plan from the registered baseline ``name`` (``random``, ``greedy``, ``local_search``, ...).

    Raises :class:`ArgumentError` (a ``ValueError``) for a negative ``seed`` or a ``budget`` below 1.
    """
    _non_negative("seed", seed)
    if budget is not None:
        _at_least_one("budget", budget)
    scenario = load_scenario(scenario)
    context = load_context(context, scenario=scenario)
    planner = scenario.plugins.baselines.get(name)
    return planner(scenario, context, seed=seed, budget=budget)


def generate(scenario: ScenarioLike, *, seed: int, count: int, split: str = "evaluation",
             start: int = 0) -> Iterable[Context]:
    """``count`` contexts of the ``split`` stream under ``seed``, drawn one at a time as they are iterated.

    The arguments are checked now, not at the first ``next()``: :class:`ArgumentError` (a ``ValueError``)
    for an unknown split or a negative seed, count or start.
    """
    if split not in SPLITS:
        raise ArgumentError(f"unknown split '{split}'{nearest(str(split), list(SPLITS))} (known: {', '.join(SPLITS)})")
    for name, value in (("seed", seed), ("count", count), ("start", start)):
        _non_negative(name, value)
    return load_scenario(scenario).contexts(split, seed, count, start)
