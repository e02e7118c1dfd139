"""Hook specifications of aehrl: everything a plugin can add.

Every hook is a *registry hook* (as in tox): it receives a :class:`~aehrl_core.registry.Registry`
and fills it with ``registry.add(key, part)``. The key is the ``type:`` value users write in
YAML. Hooks are called once per plugin manager, in registration order, the first time the
facade needs that kind of part. All hooks are documented in ``docs/hooks.md``.
"""

from __future__ import annotations

import pluggy

from aehrl_core.registry import Registry

_hookspec = pluggy.HookspecMarker("aehrl")


@_hookspec
def aehrl_register_scenarios(registry: Registry) -> None:
    """Add scenario types (``type:`` of a scenario YAML): classes that implement
    :class:`aehrl_core.domain.scenario.Scenario` (optionally its ``PlanStateHook`` and ``UpperBoundHook``).

    Called when a scenario file is loaded or ``aehrl plugins`` lists parts. ``docs/hooks.md`` shows the contract.
    """


@_hookspec
def aehrl_register_robot_types(registry: Registry) -> None:
    """Add robot types (the ``type:`` of a robot in a context): speed and image-quality tables.

    Each part is a :class:`aehrl_core.domain.robots.RobotType`. Called when a context is validated.
    """


@_hookspec
def aehrl_register_human_models(registry: Registry) -> None:
    """Add human performance models (``human_model: {type: ...}`` of a scenario).

    Each part is a class with a pydantic ``Config`` and ``from_config(config)``; the instance
    gives a classification success probability. Called when a scenario is built.
    """


@_hookspec
def aehrl_register_route_planners(registry: Registry) -> None:
    """Add route planners (``route_planner: {type: ...}``): order a robot's tasks when a plan has no route.

    Each part is a callable ``(distances, tasks) -> ordered tasks``; see the surveillance plugin.
    """


@_hookspec
def aehrl_register_encoders(registry: Registry) -> None:
    """Add option encoders (``encoder: {type: ...}`` of a hierarchy option), torch modules.

    Called when a hierarchy is validated or a policy is built.
    """


@_hookspec
def aehrl_register_policies(registry: Registry) -> None:
    """Add intra-option policies (``policy: {type: ...}`` of a hierarchy option), torch modules."""


@_hookspec
def aehrl_register_trainers(registry: Registry) -> None:
    """Add training algorithms (``trainer: {type: ...}`` of a hierarchy); PPO is built in."""


@_hookspec
def aehrl_register_baselines(registry: Registry) -> None:
    """Add non-learning planners (``aehrl baseline NAME``): callables ``(scenario, context, seed=, budget=) -> Plan``."""


@_hookspec
def aehrl_register_envs(registry: Registry) -> None:
    """Add gymnasium environments: ``registry.add("aehrl/Name-v0", "module:Class")``.

    The facade passes each to ``gymnasium.register`` (gymnasium has no entry-point loader).
    """


@_hookspec
def aehrl_register_planners(registry: Registry) -> None:
    """Add trained planners by name (``load_policy(NAME)``, ``aehrl assign NAME CONTEXT``, ``aehrl evaluate NAME``).

    Each part is the path of a folder of the plugin's package data holding ``model.pt`` and ``model.yaml`` (as
    ``aehrl train`` writes them) and ``provenance.yaml`` (:class:`aehrl_core.planning.planners.Provenance`). Called when a
    name that is no checkpoint on disk is resolved, or ``aehrl plugins`` lists parts.
    """
