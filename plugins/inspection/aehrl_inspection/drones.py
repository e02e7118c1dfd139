"""The drones (registered robot types) and the mission's tables: accuracy, review pace, points.

Nobody co-pilots a drone in this mission, so a type's three speeds are its cruise speed and its image quality is
one value; what sets the types apart here is the scenario's ``range_m`` and ``film_s`` per type.
"""

from __future__ import annotations

from aehrl_core.domain.robots import RobotType

QUADCOPTER = RobotType("quadcopter", speed_low=12.0, speed_auto=12.0, speed_high=12.0,
                       quality_low="high", quality_auto="high", quality_high="high", flies=True,
                       description="multirotor: hovers beside a pylon, short range (inspection plugin)")
FIXED_WING = RobotType("fixed_wing", speed_low=22.0, speed_auto=22.0, speed_high=22.0,
                       quality_low="upper_medium", quality_auto="upper_medium", quality_high="upper_medium",
                       flies=True, description="fixed-wing: fast, long range, circles to film (inspection plugin)")

DIFFICULTIES = ("easy", "medium", "hard")  #: how subtle a pylon's damage is, the context's ``difficulty``
#: points of a pylon whose damage is called right, by difficulty (hard pylons hide the dangerous faults)
POINTS = (1.0, 2.0, 3.0)
#: the drone's onboard detector: probability of a right call, by difficulty
ONBOARD_P = (0.85, 0.60, 0.35)
#: an inspector's probability of a right call, by skill tier (low, medium, high) and difficulty
HUMAN_P = ((0.80, 0.65, 0.50), (0.90, 0.80, 0.65), (0.97, 0.90, 0.80))
#: review time as a multiple of the scenario's ``review_s``, by cognitive tier (low, medium, high)
PACE = (1.25, 1.0, 0.8)
