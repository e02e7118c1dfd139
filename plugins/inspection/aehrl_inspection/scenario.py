"""The inspection scenario: its file's keys, its decision fields, its contexts and its simulation.

What the engine calls is the contract of ``aehrl_core/domain/scenario.py`` (``Scenario``), plus the optional
``UpperBoundHook``; the mission itself is in ``simulator.py``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Literal

import numpy as np
from pydantic import Field, ValidationInfo, model_validator

from aehrl_core.domain.base import Pair
from aehrl_core.domain.context import Context, tier_of
from aehrl_core.domain.plan import IndexedPlan, Plan, check_plan, plan_from_indices
from aehrl_core.domain.result import BusyInterval, SimulationResult, TaskRecord
from aehrl_core.domain.scenario import Expected, ScenarioConfig
from aehrl_core.domain.streams import context_rng
from aehrl_core.errors import LocatedValueError
from aehrl_core.plugins import Plugins
from aehrl_inspection import simulator as sim
from aehrl_inspection.drones import DIFFICULTIES, ONBOARD_P, PACE
from aehrl_inspection.fields import FIELDS, UNDECIDED
from aehrl_inspection.generator import generate_context

Difficulty = Literal["easy", "medium", "hard"]


class InspectionConfig(ScenarioConfig):
    """A mission after a storm: how many inspectors, drones and pylons, and the drones' and reviews' times."""

    type: Literal["inspection"] = "inspection"
    name: str = "inspection"
    inspectors: int = Field(3, ge=1, le=100)  #: the humans, who review footage
    drones: int = Field(4, ge=1, le=100)  #: the robots, drawn from ``drone_types``
    pylons: int = Field(40, ge=1, le=2000)  #: the tasks
    lines: int = Field(4, ge=1, le=50)  #: the straight power lines the pylons stand along
    area: Pair = (8000.0, 8000.0)
    drone_types: list[str] = Field(default_factory=lambda: ["quadcopter", "fixed_wing"], min_length=1)
    range_m: dict[str, float] = Field(default_factory=lambda: {"quadcopter": 9000.0, "fixed_wing": 20000.0})
    film_s: dict[str, float] = Field(default_factory=lambda: {"quadcopter": 30.0, "fixed_wing": 60.0})
    review_s: dict[Difficulty, float] = Field(
        default_factory=lambda: {"easy": 40.0, "medium": 90.0, "hard": 180.0})  #: at a medium cognitive tier
    report_s: float | None = Field(3600.0, gt=0)  #: reviews ending later score nothing; null: no deadline

    @model_validator(mode="after")
    def _known_drones(self, info: ValidationInfo) -> InspectionConfig:
        if min(self.area) <= 0:
            raise LocatedValueError(("area",), "must be two positive lengths")
        for key, table in (("range_m", self.range_m), ("film_s", self.film_s), ("review_s", self.review_s)):
            for name, value in table.items():
                if not value > 0:
                    raise LocatedValueError((key, name), f"must be positive, got {value}")
        for key, table in (("range_m", self.range_m), ("film_s", self.film_s)):
            if missing := [name for name in self.drone_types if name not in table]:
                raise LocatedValueError((key,), f"no entry for drone type(s) {', '.join(missing)} (drone_types lists "
                                                f"{', '.join(self.drone_types)})")
        missing = [d for d in DIFFICULTIES if d not in self.review_s]
        if missing:
            raise LocatedValueError(("review_s",), f"needs a time for {', '.join(missing)}")
        plugins: Plugins | None = (info.context or {}).get("plugins")
        for n, name in enumerate(self.drone_types):
            if plugins is not None and (problem := plugins.robot_types.problem(name)):
                raise LocatedValueError(("drone_types", n), problem)
        return self


class InspectionScenario:
    """A configured inspection scenario, bound to the installed plugins."""

    Config = InspectionConfig
    decision_fields = FIELDS
    fidelities = ("kinematic",)  #: straight legs at cruise speed, exact event times

    def __init__(self, config: InspectionConfig, plugins: Plugins) -> None:
        self.config, self.plugins = config, plugins
        self.drone_types = {name: plugins.robot_types.get(name) for name in config.drone_types}

    @classmethod
    def from_config(cls, config: InspectionConfig, plugins: Plugins) -> InspectionScenario:
        return cls(config, plugins)

    @property
    def name(self) -> str:
        return self.config.name

    # -- contexts ---------------------------------------------------------------------------------------------
    def context(self, split: str, seed: int, index: int) -> Context:
        c = self.config
        return generate_context(context_rng(split, seed, index), inspectors=c.inspectors, drones=c.drones,
                                pylons=c.pylons, lines=c.lines, area=c.area, drone_types=c.drone_types)

    def contexts(self, split: str, seed: int, count: int, start: int = 0) -> Iterator[Context]:
        for index in range(start, start + count):
            yield self.context(split, seed, index)

    # -- network inputs ---------------------------------------------------------------------------------------
    def features(self, context: Context) -> dict[str, np.ndarray]:
        """Inspectors: skill, cognitive (both / (pi/4)), review pace. Drones: speed / 25, range / 20 km, film
        time / 60 s. Pylons: offset from the base / the area, distance / the longest range, difficulty one-hot."""
        c, quarter = self.config, math.pi / 4
        (w, h), (bx, by) = context.area, context.base
        longest = max(c.range_m[t] for t in c.drone_types)
        humans = [[x.skill / quarter, x.cognitive / quarter, PACE[tier_of(x.cognitive)]] for x in context.humans]
        robots = [[self.drone_types[r.type].speed_auto / 25.0, c.range_m[r.type] / 20000.0, c.film_s[r.type] / 60.0]
                  for r in context.robots]
        tasks = [[(t.x - bx) / w, (t.y - by) / h, math.dist((t.x, t.y), (bx, by)) / longest,
                  *(float(t.difficulty == d) for d in DIFFICULTIES)] for t in context.tasks]
        return {"humans": np.array(humans, dtype=np.float32), "robots": np.array(robots, dtype=np.float32),
                "tasks": np.array(tasks, dtype=np.float32)}

    def feature_dims(self) -> dict[str, int]:
        return {"humans": 3, "robots": 3, "tasks": 6}

    # -- plans ------------------------------------------------------------------------------------------------
    def check(self, plan: Plan, context: Context, doc=None) -> IndexedPlan:
        return check_plan(plan, context, self.decision_fields, doc)

    def plan_from_indices(self, context: Context, choice, routes=None) -> Plan:
        j = len(context.tasks)
        full = {**{f.name: [0] * j for f in UNDECIDED}, **choice}
        return plan_from_indices(context, (*self.decision_fields, *UNDECIDED), full, routes)

    # -- simulation -------------------------------------------------------------------------------------------
    def compile(self, context: Context) -> sim.Compiled:
        c = self.config
        return sim.compile_context(context, self.drone_types, c.range_m, c.film_s, c.review_s, c.report_s)

    def expected(self, compiled: sim.Compiled, choice, routes=None, *, fidelity=None) -> Expected:
        return sim.expected(compiled, *sim.outcome(compiled, choice, routes))

    def simulate(self, context: Context, plan: Plan | IndexedPlan, *, fidelity=None, seed=None,
                 compiled=None) -> SimulationResult:
        """Scores, makespan and the records of the pylons a drone reached (the others have none and score 0)."""
        indexed = plan if isinstance(plan, IndexedPlan) else self.check(plan, context)
        compiled = compiled or self.compile(context)
        flight, reviews = sim.outcome(compiled, indexed.choice, indexed.routes)
        score, makespan = sim.expected(compiled, flight, reviews)
        ok = sim.scored(compiled, reviews)
        sampled = None
        if seed is not None:
            draws = np.random.default_rng(seed).random(len(compiled.points))
            sampled = float(sum(pts for pts, draw, p, good in zip(compiled.points, draws, reviews.p, ok)
                                if good and draw < p))
        humans = [h.id for h in context.humans]
        robot_of = {t: r for r, pylons in enumerate(flight.visited) for t in pylons}
        tasks = {}
        for t, task in enumerate(context.tasks):
            if flight.ready[t] is None:
                continue
            r, d = robot_of[t], int(indexed.choice["detect"][t])
            tasks[task.id] = TaskRecord(
                robot=context.robots[r].id, nav="auto", capture="auto", detect="onboard" if d == 0 else humans[d - 1],
                arrive=flight.arrive[t], capture_end=flight.ready[t], start=reviews.start[t], end=reviews.end[t],
                quality=self.drone_types[context.robots[r].type].quality_auto, p=reviews.p[t],
                points=compiled.points[t], scored=ok[t])
        busy = {h: [BusyInterval(s, e, "classify", context.tasks[t].id, context.robots[robot_of[t]].id)
                    for s, e, t in reviews.busy[n]] for n, h in enumerate(humans)}
        return SimulationResult(expected=score, normalised=score / compiled.total_points, makespan=makespan,
                                total_points=compiled.total_points, fidelity=fidelity or "kinematic",
                                sampled=sampled, sample_seed=seed, tasks=tasks, humans=busy,
                                robots={r.id: flight.home[n] for n, r in enumerate(context.robots)})

    # -- how far from optimal (the optional UpperBoundHook) ---------------------------------------------------
    def upper_bound(self, context: Context, compiled: sim.Compiled | None = None) -> float:
        """No plan scores more: each pylon at the best call any drone that can fly out and back to it could
        bring in by the report time (straight from the base, no queue), summed over the pylons."""
        compiled = compiled or self.compile(context)
        limit = math.inf if compiled.report_s is None else compiled.report_s
        total = 0.0
        for t, d in enumerate(compiled.difficulty):
            far = compiled.distance(0, t + 1)
            best = 0.0
            for r in range(len(compiled.speed)):
                if 2 * far > compiled.range_m[r]:
                    continue
                ready = far / compiled.speed[r] + compiled.film_s[r]
                if ready <= limit:
                    best = max(best, ONBOARD_P[d])
                best = max([best, *(p[d] for p, s in zip(compiled.human_p, compiled.review_s)
                                    if ready + s[d] <= limit)])
            total += compiled.points[t] * best
        return total
