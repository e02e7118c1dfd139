"""The surveillance robots and image tables (paper Tables I and II, docs/model.md §4.1)."""

from __future__ import annotations

from aehrl_core.domain.robots import QUALITIES, RobotType

UAV = RobotType("uav", speed_low=10.0, speed_auto=15.0, speed_high=22.0,
                quality_low="low", quality_auto="medium", quality_high="upper_medium",
                flies=True, description="aerial vehicle (DJI Mavic 2 Pro in the paper)")
UGV = RobotType("ugv", speed_low=4.0, speed_auto=6.0, speed_high=9.0,
                quality_low="medium", quality_auto="upper_medium", quality_high="high",
                turns_in_place=True, description="ground vehicle (Clearpath Moose in the paper)")

#: capture time at a POI, seconds
CAPTURE_S = 10.0
#: points by difficulty: won when correct, lost when wrong
POINTS = {"easy": 15.0, "medium": 25.0, "hard": 35.0}
DIFFICULTY_INDEX = {"easy": 0, "medium": 1, "hard": 2}

#: paper Table II: quality -> difficulty -> (t_bar seconds, P_rc onboard success)
IMAGE_TABLE: dict[str, dict[str, tuple[float, float]]] = {
    "low": {"easy": (45.0, 0.5), "medium": (125.0, 0.3), "hard": (245.0, 0.1)},
    "medium": {"easy": (35.0, 0.6), "medium": (95.0, 0.4), "hard": (195.0, 0.2)},
    "upper_medium": {"easy": (25.0, 0.7), "medium": (65.0, 0.5), "hard": (145.0, 0.3)},
    "high": {"easy": (15.0, 0.8), "medium": (35.0, 0.6), "hard": (95.0, 0.4)},
}
assert tuple(IMAGE_TABLE) == QUALITIES

#: the same table indexed [quality index][difficulty index]
T_BAR = [[IMAGE_TABLE[q][d][0] for d in POINTS] for q in QUALITIES]
P_RC = [[IMAGE_TABLE[q][d][1] for d in POINTS] for q in QUALITIES]
