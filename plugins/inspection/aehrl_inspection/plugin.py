"""The inspection plugin: registers its scenario type, its drones and its baseline through the aehrl hooks."""

from __future__ import annotations

from aehrl_core import hookimpl
from aehrl_inspection.baselines import sectors
from aehrl_inspection.drones import FIXED_WING, QUADCOPTER
from aehrl_inspection.scenario import InspectionScenario


@hookimpl
def aehrl_register_scenarios(registry) -> None:
    registry.add("inspection", InspectionScenario)  # the `type: inspection` of a scenario file


@hookimpl
def aehrl_register_robot_types(registry) -> None:
    registry.add("quadcopter", QUADCOPTER)  # the `type` of a context's robots
    registry.add("fixed_wing", FIXED_WING)


@hookimpl
def aehrl_register_baselines(registry) -> None:
    registry.add("sectors", sectors)  # `aehrl baseline sectors`, `aehrl evaluate ... sectors`
