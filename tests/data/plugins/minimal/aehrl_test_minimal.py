"""A test plugin: the ``minimal`` scenario, which has the members of ``aehrl_core.domain.scenario.Scenario``
and nothing else (no plan-state hook, no upper bound, no baselines of its own); with ``improves: true`` it is an
:class:`ImprovingScenario`, which also has the optional improver (``ImproverHook``).

Two decision fields (``robot``; ``detect``: ``onboard`` or a human) and a trivial simulator: a task scores
1 onboard, 2 when a human classifies it, less each task that human already has; the makespan is the most
tasks any robot carries. ``tests/train/test_minimal_scenario.py`` puts this folder on ``sys.path`` (the
``aehrl`` entry point is in the ``.dist-info`` beside it) and trains it. Not part of the package.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field

from aehrl_core import hookimpl
from aehrl_core.config.scenario import ScenarioConfig
from aehrl_core.domain.context import Context
from aehrl_core.domain.fields import DecisionField
from aehrl_core.domain.plan import IndexedPlan, Plan, check_plan, plan_from_indices
from aehrl_core.domain.result import SimulationResult
from aehrl_core.domain.scenario import Expected
from aehrl_core.domain.streams import context_rng


class MinimalConfig(ScenarioConfig):
    type: Literal["minimal"] = "minimal"
    name: str = "minimal"
    humans: int = Field(2, ge=1)
    robots: int = Field(2, ge=1)
    tasks: int = Field(4, ge=1)
    improves: bool = False  #: an ImprovingScenario: the same, with the improver hook


@dataclass(frozen=True)
class Compiled:
    total_points: float
    humans: int


class MinimalScenario:
    Config = MinimalConfig
    decision_fields = (DecisionField("robot", "robots"), DecisionField("detect", "humans", "onboard"))
    fidelities = ("count",)

    def __init__(self, config: MinimalConfig, plugins) -> None:
        self.config, self.plugins = config, plugins

    @classmethod
    def from_config(cls, config: MinimalConfig, plugins) -> MinimalScenario:
        return (ImprovingScenario if config.improves else cls)(config, plugins)

    @property
    def name(self) -> str:
        return self.config.name

    def context(self, split: str, seed: int, index: int) -> Context:
        rng, c = context_rng(split, seed, index), self.config
        cells = rng.permutation(99)[:c.tasks] + 1  # distinct cells of a 10 x 10 grid, never the base's (0, 0)
        return Context.model_validate({
            "area": (100.0, 100.0), "base": (0.0, 0.0),
            "humans": [{"id": f"h{n}", "cognitive": 0.1, "skill": float(rng.uniform(0.05, 0.7))}
                       for n in range(c.humans)],
            "robots": [{"id": f"r{n}", "type": "uav"} for n in range(c.robots)],
            "tasks": [{"id": f"t{n}", "x": 10.0 * (cell % 10), "y": 10.0 * (cell // 10), "difficulty": "easy"}
                      for n, cell in enumerate(cells)]})

    def contexts(self, split: str, seed: int, count: int, start: int = 0) -> Iterator[Context]:
        for index in range(start, start + count):
            yield self.context(split, seed, index)

    def features(self, context: Context) -> dict[str, np.ndarray]:
        return {"humans": np.array([[h.skill] for h in context.humans], dtype=np.float32),
                "robots": np.ones((len(context.robots), 1), dtype=np.float32),
                "tasks": np.array([[t.x / 100, t.y / 100] for t in context.tasks], dtype=np.float32)}

    def feature_dims(self) -> dict[str, int]:
        return {"humans": 1, "robots": 1, "tasks": 2}

    def check(self, plan: Plan, context: Context, doc=None) -> IndexedPlan:
        return check_plan(plan, context, self.decision_fields, doc)

    def plan_from_indices(self, context: Context, choice, routes=None) -> Plan:
        full = {**choice, "nav": [0] * len(context.tasks), "capture": [0] * len(context.tasks)}
        fields = (*self.decision_fields, DecisionField("nav", "humans", "auto"), DecisionField("capture", "humans", "auto"))
        return plan_from_indices(context, fields, full, routes)

    def compile(self, context: Context) -> Compiled:
        return Compiled(total_points=2.0 * len(context.tasks), humans=len(context.humans))

    def expected(self, compiled: Compiled, choice, routes=None, *, fidelity=None) -> Expected:
        load = [0] * compiled.humans
        score = 0.0
        for d in np.asarray(choice["detect"]).tolist():
            if d == 0:
                score += 1.0
            else:
                score += 2.0 - 0.5 * load[d - 1]
                load[d - 1] += 1
        makespan = float(np.bincount(np.asarray(choice["robot"])).max())
        return Expected(score, makespan)

    def simulate(self, context: Context, plan, *, fidelity=None, seed=None, compiled=None) -> SimulationResult:
        indexed = plan if isinstance(plan, IndexedPlan) else self.check(plan, context)
        compiled = compiled or self.compile(context)
        score, makespan = self.expected(compiled, indexed.choice)
        return SimulationResult(expected=score, normalised=score / compiled.total_points, makespan=makespan,
                                total_points=compiled.total_points, fidelity=fidelity or "count",
                                sampled=None if seed is None else score, sample_seed=seed, tasks={}, humans={},
                                robots={})


class ImprovingScenario(MinimalScenario):
    """The minimal scenario with an improver: single changes drawn from ``seed``, each kept where it scores more."""

    def improve(self, context: Context, starts, *, seed: int, budget: int | None, own_starts: bool = False
                ) -> dict[str, np.ndarray]:
        compiled, left = self.compile(context), 100 if budget is None else budget
        plans = [{f.name: np.array(p[f.name], dtype=np.int64) for f in self.decision_fields} for p in starts]
        if own_starts:  # every task onboard, on the first robot
            plans.append({f.name: np.zeros(len(context.tasks), dtype=np.int64) for f in self.decision_fields})
        scores = [self.expected(compiled, p).score for p in plans[:left]]
        best, score = plans[int(np.argmax(scores))], max(scores)
        rng, left = np.random.default_rng(seed), left - len(scores)
        sizes = {"robot": len(context.robots), "detect": len(context.humans) + 1}
        while left > 0:
            name = ("robot", "detect")[int(rng.integers(2))]
            trial = {f: a.copy() for f, a in best.items()}
            trial[name][rng.integers(len(context.tasks))] = rng.integers(sizes[name])
            left -= 1
            if (s := self.expected(compiled, trial).score) > score:
                best, score = trial, s
        return best


@hookimpl
def aehrl_register_scenarios(registry) -> None:
    registry.add("minimal", MinimalScenario)
