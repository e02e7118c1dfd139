"""Registers the ``quadruped`` robot type through the ``aehrl_register_robot_types`` hook.

A legged robot (think Boston Dynamics Spot): faster than a UGV, slower than a UAV, and a
steady, low camera -- so co-capturing with an expert gives the best images of all.
Use it in a scenario with ``robot_types: [uav, ugv, quadruped]`` (see ``mixed_team.yaml``).
"""

from __future__ import annotations

from aehrl_core import hookimpl
from aehrl_core.domain.robots import RobotType

QUADRUPED = RobotType(
    "quadruped", speed_low=5.0, speed_auto=8.0, speed_high=11.0,
    quality_low="medium", quality_auto="upper_medium", quality_high="high",
    turns_in_place=True, description="legged robot (example plugin)")


@hookimpl
def aehrl_register_robot_types(registry) -> None:
    registry.add("quadruped", QUADRUPED)
