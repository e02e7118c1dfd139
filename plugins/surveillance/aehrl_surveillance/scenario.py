"""The surveillance scenario: its config, decision fields, contexts and simulation.

It ties the parts the plugins registered together -- robot types, the human model, the route
planner -- and is what the engine gets from ``plugins.scenarios.get("surveillance")``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Annotated, Any, Literal, get_args

import numpy as np
from pydantic import (BeforeValidator, Field, TypeAdapter, ValidationError, ValidationInfo, field_validator,
                      model_validator)

from aehrl_core.config.loader import document_from, located, validate
from aehrl_core.config.parts import PartSpec, resolve
from aehrl_core.config.scenario import ScenarioConfig
from aehrl_core.domain.base import Pair, StrictModel
from aehrl_core.domain.context import Context
from aehrl_core.domain.fields import DecisionField
from aehrl_core.domain.plan import IndexedPlan, Plan, check_plan, plan_from_indices
from aehrl_core.domain.result import BusyInterval, SimulationResult, TaskRecord
from aehrl_core.domain.robots import QUALITIES
from aehrl_core.domain.scenario import Expected
from aehrl_core.domain.streams import context_rng
from aehrl_core.errors import LocatedValueError
from aehrl_core.plugins import Plugins
from aehrl_surveillance import features as ft
from aehrl_surveillance.bound import upper_bound
from aehrl_surveillance.fields import CAPTURE, DETECT, FIELDS, NAV
from aehrl_surveillance.generator import generate_context, team_sizes
from aehrl_surveillance.local_search import improved
from aehrl_surveillance.outcome import DIMS as OUTCOME_DIMS
from aehrl_surveillance.outcome import outcome_rows
from aehrl_surveillance.physics import PhysicsConfig, physics_legs
from aehrl_surveillance.simulator import (KIND_NAMES, CompiledContext, Outcome, compile_context,
                                          expected_score, kinematic_legs, run_events)

Fidelity = Literal["kinematic", "physics"]


class SizeRange(StrictModel):
    """A count drawn per context, ``{min: 5, max: 20}`` (docs/model.md §2.2: one draw scales every range)."""

    min: int = Field(ge=1)
    max: int = Field(ge=1)

    @model_validator(mode="after")
    def _ordered(self) -> SizeRange:
        if self.max <= self.min:
            raise LocatedValueError(("max",), f"must be greater than min ({self.min}); a fixed count is a number")
        return self


def _count(limit: int) -> Any:
    """A count of entities: a number in ``[1, limit]``, or a :class:`SizeRange` inside it."""
    number = TypeAdapter(Annotated[int, Field(strict=True, ge=1, le=limit)])

    def check(value: Any) -> int | SizeRange:
        if isinstance(value, list):
            raise ValueError("a count is a number or a range {min: N, max: M}")
        if not isinstance(value, (dict, SizeRange)):
            try:
                return number.validate_python(value)
            except ValidationError as exc:
                raise located(exc) from None
        try:
            drawn = SizeRange.model_validate(value)
        except ValidationError as exc:
            raise located(exc, SizeRange) from None
        if drawn.max > limit:
            raise LocatedValueError(("max",), f"must be at most {limit} (got {drawn.max})")
        return drawn

    return Annotated[int | SizeRange, BeforeValidator(check)]


class SurveillanceConfig(ScenarioConfig):
    """A surveillance setting (docs/model.md §2.2): team sizes, area, and the models used."""

    type: Literal["surveillance"] = "surveillance"
    name: str = "surveillance"
    humans: _count(1000) = 5
    robots: _count(1000) = 7
    tasks: _count(10000) = 50
    area: Pair = (2000.0, 2000.0)
    robot_types: list[str] = Field(default_factory=lambda: ["uav", "ugv"], min_length=1)
    human_model: PartSpec = PartSpec(type="paper")
    route_planner: str = "nearest_neighbour"
    fidelity: Fidelity = "kinematic"
    deadline_s: float | None = Field(None, gt=0)  #: classifications ending later score 0
    physics: PhysicsConfig = PhysicsConfig()

    @field_validator("area")
    @classmethod
    def _positive_area(cls, value: tuple[float, float]) -> tuple[float, float]:
        if min(value) <= 0:
            raise ValueError("must be two positive lengths")
        return value

    @model_validator(mode="after")
    def _known_parts(self, info: ValidationInfo) -> SurveillanceConfig:
        plugins: Plugins | None = (info.context or {}).get("plugins")
        if plugins is None:
            return self
        for n, name in enumerate(self.robot_types):
            if problem := plugins.robot_types.problem(name):
                raise LocatedValueError(("robot_types", n), problem)
        resolve(self.human_model, plugins.human_models, ("human_model",))
        if problem := plugins.route_planners.problem(self.route_planner):
            raise LocatedValueError(("route_planner",), problem)
        return self


class SurveillanceScenario:
    """A configured surveillance scenario, bound to the installed plugins."""

    Config = SurveillanceConfig
    decision_fields: tuple[DecisionField, ...] = FIELDS
    fidelities: tuple[str, ...] = get_args(Fidelity)

    def __init__(self, config: SurveillanceConfig, plugins: Plugins) -> None:
        self.config = config
        self.plugins = plugins
        model_cls, model_config = resolve(config.human_model, plugins.human_models, ("human_model",))
        self.human_model = model_cls.from_config(model_config)
        self.route_planner = plugins.route_planners.get(config.route_planner)
        self.robot_types = {name: plugins.robot_types.get(name) for name in plugins.robot_types.names()}

    @classmethod
    def from_config(cls, config: SurveillanceConfig, plugins: Plugins) -> SurveillanceScenario:
        return cls(config, plugins)

    def replace(self, **changes) -> SurveillanceScenario:
        """The same scenario with some config keys changed (validated like a file would be)."""
        data = {**self.config.model_dump(mode="python"), **changes}
        config = validate(self.Config, document_from(data, f"<{self.name}>"), context={"plugins": self.plugins})
        return type(self)(config, self.plugins)

    @property
    def name(self) -> str:
        return self.config.name

    # -- contexts -------------------------------------------------------------------------
    def generate(self, rng: np.random.Generator) -> Context:
        c = self.config
        sizes = team_sizes(rng, {name: (n.min, n.max) if isinstance(n, SizeRange) else n
                                 for name, n in (("humans", c.humans), ("robots", c.robots), ("tasks", c.tasks))})
        return generate_context(rng, **sizes, area=c.area, robot_types=c.robot_types)

    def context(self, split: str, seed: int, index: int) -> Context:
        """Context ``index`` of the ``split`` stream under ``seed`` (docs/model.md §2.2)."""
        return self.generate(context_rng(split, seed, index))

    def contexts(self, split: str, seed: int, count: int, start: int = 0) -> Iterator[Context]:
        for index in range(start, start + count):
            yield self.context(split, seed, index)

    # -- network inputs ---------------------------------------------------------------------
    def features(self, context: Context) -> dict[str, np.ndarray]:
        """Per-entity features ``{"humans": (k, h), "robots": (i, r), "tasks": (j, w)}`` (float32)."""
        return {"humans": ft.human_features(context),
                "robots": ft.robot_features(context, self.robot_types, self.config.robot_types),
                "tasks": ft.task_features(context)}

    def feature_dims(self) -> dict[str, int]:
        return {"humans": ft.HUMAN_DIM, "robots": ft.robot_dim(self.config.robot_types), "tasks": ft.TASK_DIM}

    # -- plan-state (docs/model.md §6.6) -------------------------------------------------------
    def plan_inputs(self, contexts: Sequence[Context]) -> dict[str, np.ndarray]:
        """What :meth:`plan_state` reads, stacked over contexts of one team size."""
        return _plan_state().plan_inputs(contexts, self.robot_types)

    def plan_state_dims(self) -> dict[str, int]:
        return dict(_plan_state().DIMS)

    def plan_state(self, inputs, decisions, previous=None):
        """Routes, times, image quality and human load that ``decisions`` (index tensors) imply."""
        return _plan_state().plan_state(inputs, decisions, self.config.deadline_s, previous)

    # -- outcome (docs/model.md §6.7) ----------------------------------------------------------
    def outcome_dims(self) -> dict[str, int]:
        return dict(OUTCOME_DIMS)

    def outcome(self, compiled: CompiledContext, choice: dict[str, Sequence[int]]) -> dict[str, np.ndarray]:
        """The exact simulation's records of the whole plan ``choice``, scaled (``aehrl_surveillance.outcome``)."""
        out, routes = self.run(compiled, choice, record=True)
        return outcome_rows(compiled, out, routes, self.config.deadline_s)

    # -- plans ----------------------------------------------------------------------------
    def check(self, plan: Plan, context: Context, doc=None) -> IndexedPlan:
        return check_plan(plan, context, self.decision_fields, doc)

    def plan_from_indices(self, context: Context, choice: dict[str, Sequence[int]],
                          routes: Sequence[Sequence[int] | None] | None = None) -> Plan:
        return plan_from_indices(context, self.decision_fields, choice, routes)

    # -- simulation -----------------------------------------------------------------------
    def compile(self, context: Context) -> CompiledContext:
        return compile_context(context, self.robot_types, self.human_model.for_humans(context.humans))

    def routes_for(self, compiled: CompiledContext, robot: Sequence[int],
                   given: Sequence[Sequence[int] | None] | None = None) -> list[list[int]]:
        """Visiting order per robot: the given route, else the configured route planner's."""
        per_robot: list[list[int]] = [[] for _ in compiled.speeds]
        for t, r in enumerate(robot):
            per_robot[r].append(t)
        return [list(given[r]) if given is not None and given[r] is not None
                else self.route_planner(compiled.dist, tasks, compiled.base)
                for r, tasks in enumerate(per_robot)]

    def legs(self, compiled: CompiledContext, routes: Sequence[Sequence[int]], nav: Sequence[int],
             fidelity: Fidelity) -> list[list[float]]:
        if fidelity == "kinematic":
            return kinematic_legs(compiled, routes, nav)
        return physics_legs(compiled, routes, nav, self.config.physics)

    def run(self, compiled: CompiledContext, choice: dict[str, Sequence[int]],
            routes: Sequence[Sequence[int] | None] | None = None, *, fidelity: Fidelity | None = None,
            record: bool = False) -> tuple[Outcome, list[list[int]]]:
        """Simulate index arrays (the :class:`IndexedPlan` convention); the fast path training uses."""
        robot = np.asarray(choice["robot"]).tolist()
        nav = (np.asarray(choice["nav"]) - NAV.offset).tolist()  # the simulator's convention: -1 for the token
        capture = (np.asarray(choice["capture"]) - CAPTURE.offset).tolist()
        detect = (np.asarray(choice["detect"]) - DETECT.offset).tolist()
        order = self.routes_for(compiled, robot, routes)
        legs = self.legs(compiled, order, nav, fidelity or self.config.fidelity)
        record = record or self.config.deadline_s is not None
        return run_events(compiled, order, legs, nav, capture, detect, record=record), order

    def expected(self, compiled: CompiledContext, choice: dict[str, Sequence[int]],
                 routes: Sequence[Sequence[int] | None] | None = None, *,
                 fidelity: Fidelity | None = None) -> Expected:
        """The expected score and the makespan of one plan given as index arrays."""
        out, _ = self.run(compiled, choice, routes, fidelity=fidelity)
        return Expected(expected_score(compiled, out.p, out.end, self.config.deadline_s), out.makespan)

    def simulate(self, context: Context, plan: Plan | IndexedPlan, *, fidelity: Fidelity | None = None,
                 seed: int | None = None, compiled: CompiledContext | None = None) -> SimulationResult:
        """The full result of one plan (docs/model.md §4.5): scores, makespan and every record."""
        indexed = plan if isinstance(plan, IndexedPlan) else self.check(plan, context)
        compiled = compiled or self.compile(context)
        fidelity = fidelity or self.config.fidelity
        out, order = self.run(compiled, indexed.choice, indexed.routes, fidelity=fidelity, record=True)
        deadline = self.config.deadline_s
        scored = [deadline is None or e <= deadline for e in out.end]
        expected = expected_score(compiled, out.p, out.end, deadline)
        sampled = None
        if seed is not None:
            draws = np.random.default_rng(seed).random(len(out.p))
            sampled = float(sum((pts if d < p else -pts) for pts, d, p, ok
                                in zip(compiled.points, draws, out.p, scored) if ok))
        return self._result(context, compiled, indexed, out, expected, sampled, seed, scored, fidelity)

    def _result(self, context, compiled, indexed, out, expected, sampled, seed, scored, fidelity) -> SimulationResult:
        names = {f.name: f.choices([e.id for e in getattr(context, f.candidates)]) for f in self.decision_fields}
        tasks = {}
        for t, task in enumerate(context.tasks):
            pick = {f.name: names[f.name][int(indexed.choice[f.name][t])] for f in self.decision_fields}
            tasks[task.id] = TaskRecord(
                **pick, arrive=out.arrive[t], capture_end=out.capture_end[t], start=out.start[t],
                end=out.end[t], quality=QUALITIES[out.quality[t]], p=out.p[t], points=compiled.points[t],
                scored=scored[t])
        humans = {
            h.id: [BusyInterval(s, e, KIND_NAMES[kind], context.tasks[t].id, tasks[context.tasks[t].id].robot)
                   for s, e, kind, t in out.busy[n]]
            for n, h in enumerate(context.humans)}
        robots = {r.id: out.robot_end[n] for n, r in enumerate(context.robots)}
        return SimulationResult(expected=expected, normalised=expected / compiled.total_points,
                                makespan=out.makespan, total_points=compiled.total_points, fidelity=fidelity,
                                sampled=sampled, sample_seed=seed, tasks=tasks, humans=humans, robots=robots)

    # -- how far from optimal -----------------------------------------------------------------
    def upper_bound(self, context: Context, compiled: CompiledContext | None = None) -> float | None:
        """An upper bound on the expected score of every plan on ``context`` (``aehrl_surveillance.bound``).

        None when the human model offers no ``ceiling`` (a plugin model the bound cannot see into).
        """
        ceiling = getattr(self.human_model, "ceiling", None)
        if ceiling is None:
            return None
        slack = self.config.physics.arrive_tolerance if self.config.fidelity == "physics" else 0.0
        return upper_bound(compiled or self.compile(context), ceiling(context.humans), self.config.deadline_s,
                           slack_m=slack)


    def improve(self, context: Context, starts: Sequence[dict[str, Sequence[int]]], *, seed: int,
                budget: int | None, own_starts: bool = False) -> dict[str, np.ndarray]:
        """Local search from ``starts`` (and, with ``own_starts``, the structured plans): the
        :class:`~aehrl_core.domain.scenario.ImproverHook` (``aehrl_surveillance.local_search.improved``)."""
        return improved(self, context, starts, seed=seed, budget=budget, own_starts=own_starts)


def _plan_state():
    """The plan-state module (:mod:`aehrl_surveillance.plan_state`), imported on first use."""
    from aehrl_surveillance import plan_state  # defers torch: the simulator workers and the baselines never need it

    return plan_state
