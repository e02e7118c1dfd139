"""The scenario contract: what a scenario plugin offers the engine, and nothing more.

A scenario plugin registers a class (``registry.add("surveillance", SurveillanceScenario)`` in
``aehrl_register_scenarios``); the engine builds it with ``from_config(config, plugins)`` and then calls
only the members of :class:`Scenario` below. The surveillance plugin is one implementation;
``tests/data/plugins/minimal`` is another, with nothing but these members, and it trains.

Optional hooks are Protocols of their own, so a scenario without them still satisfies :class:`Scenario`.
The engine detects one with ``isinstance(scenario, PlanStateHook)`` (or :class:`UpperBoundHook`, ...): a
runtime-checkable Protocol's ``isinstance`` asks only whether every member is present, so a scenario
offers a hook by defining all of its methods, and lacks it by defining none.

Index arrays follow :class:`~aehrl_core.domain.plan.IndexedPlan`: per decision field, ``(j,)`` ints in
task order, where a field with a token (``auto``/``onboard``) uses ``0`` for it and ``e + 1`` for entity
``e`` (:meth:`~aehrl_core.domain.fields.DecisionField.offset`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar, NamedTuple, Protocol, Union, runtime_checkable

import numpy as np

from aehrl_core.config.loader import Document
from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.context import Context
from aehrl_core.domain.fields import DecisionField
from aehrl_core.domain.plan import IndexedPlan, Plan
from aehrl_core.domain.result import SimulationResult
from aehrl_core.errors import ArgumentError
from aehrl_core.plugins import Plugins

#: index arrays of one plan: ``{field name: (j,) ints}`` (the IndexedPlan convention)
Choice = Mapping[str, Sequence[int]]
#: per robot, task indices in visiting order, or None for the scenario's default route
Routes = Sequence[Sequence[int] | None]
#: what the API's ``scenario=`` arguments take: a scenario, its config, a file, a setting name, None (the default)
ScenarioLike = Union["Scenario", "ScenarioConfig", str, Path, None]


class Expected(NamedTuple):
    """What :meth:`Scenario.expected` returns of one plan: its expected score (training's reward) and makespan."""

    score: float
    makespan: float


class ScenarioConfig(StrictModel):
    """Keys every scenario file has; a scenario plugin's ``Config`` subclasses this."""

    type: str
    name: str
    description: str = ""


@runtime_checkable
class CompiledContext(Protocol):
    """A context prepared for fast repeated simulation (``Scenario.compile``); opaque to the engine but for
    its total points, the most any plan could score (normalised scores divide by it)."""

    total_points: float


@runtime_checkable
class Scenario(Protocol):
    """A configured scenario: its decision fields, its context stream, the network's inputs and its simulator.

    Called by the engine as follows (``aehrl_core/`` holds no other use):

    - ``Config``, ``decision_fields`` and ``from_config`` on the registered *class*: loading a scenario file,
      checking that a hierarchy's options cover the fields, rebuilding a scenario from a saved config;
    - ``context``/``contexts``: the seeded streams (``aehrl_core.domain.streams.context_rng``);
    - ``features``/``feature_dims``: per-entity inputs ``{"humans": (k, h), "robots": (i, r), "tasks": (j, w)}``;
    - ``check``/``plan_from_indices``: a plan in the format of docs/model.md §3 to index arrays and back;
    - ``compile``/``expected``: the fast path training scores with; ``simulate``: the full result;
    - ``fidelities``: the simulators ``simulate(fidelity=...)`` accepts (``aehrl simulate --fidelity``).
    """

    #: the pydantic model of the scenario's file, a subclass of ScenarioConfig
    Config: ClassVar[type[ScenarioConfig]]
    #: what a plan decides per task; hierarchies group these into options
    decision_fields: ClassVar[tuple[DecisionField, ...]]
    #: the simulators ``simulate`` offers, the configured default among them
    fidelities: ClassVar[tuple[str, ...]]
    config: ScenarioConfig
    plugins: Plugins

    @classmethod
    def from_config(cls, config: Any, plugins: Plugins) -> Scenario:
        """The scenario ``config`` (an instance of ``cls.Config``) describes, bound to ``plugins``."""
        ...

    @property
    def name(self) -> str:
        """The setting's name (``setting_a``): run directories, reports and MLflow tags carry it."""
        ...

    def context(self, split: str, seed: int, index: int) -> Context:
        """Context ``index`` of the ``split`` stream under ``seed``: the same one on every call and machine."""
        ...

    def contexts(self, split: str, seed: int, count: int, start: int = 0) -> Iterator[Context]:
        """Contexts ``start .. start + count - 1`` of the stream, drawn one at a time."""
        ...

    def features(self, context: Context) -> dict[str, np.ndarray]:
        """float32 features per entity kind: ``{"humans": (k, h), "robots": (i, r), "tasks": (j, w)}``."""
        ...

    def feature_dims(self) -> dict[str, int]:
        """``{"humans": h, "robots": r, "tasks": w}``, the widths :meth:`features` returns."""
        ...

    def check(self, plan: Plan, context: Context, doc: Document | None = None) -> IndexedPlan:
        """``plan`` as index arrays; raises PlanError naming the entry (``doc`` locates it in its file)."""
        ...

    def plan_from_indices(self, context: Context, choice: Choice, routes: Routes | None = None) -> Plan:
        """The inverse of :meth:`check`."""
        ...

    def compile(self, context: Context) -> CompiledContext:
        """What :meth:`expected` and :meth:`simulate` need of ``context``, computed once."""
        ...

    def expected(self, compiled: CompiledContext, choice: Choice, routes: Routes | None = None, *,
                 fidelity: str | None = None) -> Expected:
        """The expected score and the makespan of one plan given as index arrays: training's reward."""
        ...

    def simulate(self, context: Context, plan: Plan | IndexedPlan, *, fidelity: str | None = None,
                 seed: int | None = None, compiled: CompiledContext | None = None) -> SimulationResult:
        """The full result of one plan; with ``seed``, also a sampled score (``result.sampled``)."""
        ...


@runtime_checkable
class PlanStateHook(Protocol):
    """Optional: the plan-state a partial plan implies (docs/model.md §6.6), which plan-aware options read in ``A_pre``.

    Without it (or with a hierarchy's ``paper: true``) no option sees a plan-state.
    """

    def plan_inputs(self, contexts: Sequence[Context]) -> dict[str, np.ndarray]:
        """What :meth:`plan_state` reads, stacked over contexts of one team size: ``{name: (B, ...)}``."""
        ...

    def plan_state_dims(self) -> dict[str, int]:
        """Per entity kind, the width of the plan-state features :meth:`plan_state` returns."""
        ...

    def plan_state(self, inputs: Mapping[str, Any], decisions: Mapping[str, Any], previous: Any = None) -> Any:
        """A :class:`~aehrl_core.models.plan_state.PlanState` for the decisions so far (index tensors
        ``(B, j)``); ``previous`` is the last one, for a hook that can update instead of recomputing."""
        ...


@runtime_checkable
class UpperBoundHook(Protocol):
    """Optional: a bound no plan's expected score on a context exceeds (``aehrl_core.evaluate.bound``)."""

    def upper_bound(self, context: Context, compiled: CompiledContext | None = None) -> float | None:
        """The bound, or None where the scenario cannot bound this context."""
        ...


@runtime_checkable
class OutcomeHook(Protocol):
    """Optional: the exact outcome of a whole plan as network inputs (docs/model.md §6.7), which options read beside a
    hierarchy's reference plan. Without it a reference still enters through its decisions alone.

    Outcomes come from the exact simulation (waiting included), scaled to stay O(1) when the team, the POIs and
    the mission grow; they are inputs, never the reward.
    """

    def outcome_dims(self) -> dict[str, int]:
        """Per entity kind, the width of the rows :meth:`outcome` returns."""
        ...

    def outcome(self, compiled: CompiledContext, choice: Choice) -> dict[str, np.ndarray]:
        """float32 rows per entity kind, ``{"humans": (k, p_h), "robots": (i, p_r), "tasks": (j, p_t)}``, in
        context order, of the plan ``choice`` (index arrays)."""
        ...


@runtime_checkable
class ImproverHook(Protocol):
    """Optional: a search that improves given plans, which the engine asks for where it finishes a plan by search:
    ``polish=CALLS`` (``aehrl_core.planning.assign``), what the search a policy guides leaves of its budget
    (``search@CALLS``, ``aehrl_core.planning.search``) and an imitation teacher that starts from the policy's own
    plans (``imitation.polish_from``). Without it those are refused in one line (:func:`improver`).
    """

    def improve(self, context: Context, starts: Sequence[Choice], *, seed: int, budget: int | None,
                own_starts: bool = False) -> dict[str, np.ndarray]:
        """A plan (index arrays) no worse than the first of ``starts``, found in ``budget`` simulations in all, the
        starts' included (None: the scenario's default); ``own_starts``: the search may also start from plans of the
        scenario's own, tried after ``starts``. The same plan for the same ``seed``."""
        ...


def improver(scenario: Scenario, asked: str) -> ImproverHook:
    """``scenario`` as the :class:`ImproverHook` that ``asked`` (what needs it: ``"polish"``) needs; a scenario
    without it raises :class:`~aehrl_core.errors.ArgumentError` in one line."""
    if not isinstance(scenario, ImproverHook):
        raise ArgumentError(f"{asked} needs a scenario that improves plans (`improve`, docs/hooks.md); "
                            f"{scenario.name} has none")
    return scenario
