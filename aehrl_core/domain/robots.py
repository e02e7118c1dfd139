"""Robot types as data: speed and image quality by who co-controls (paper Table I).

A robot type is registered by a plugin through ``aehrl_register_robot_types``; contexts name it
in ``robots[].type``. Operator tiers follow docs/model.md §4.1: W.LO / W.MO / W.HO, W.MO equals auto.
"""

from __future__ import annotations

from dataclasses import dataclass

#: image quality levels, worst first (the rows of paper Table II)
QUALITIES = ("low", "medium", "upper_medium", "high")
#: operator tiers, index 0..2; "auto" is the robot alone
TIERS = ("low", "medium", "high")


@dataclass(frozen=True)
class RobotType:
    """One robot type's tables. Speeds in m/s; qualities are names from :data:`QUALITIES`."""

    name: str
    speed_low: float
    speed_auto: float
    speed_high: float
    quality_low: str
    quality_auto: str
    quality_high: str
    flies: bool = False  #: takes off once and lands once (physics fidelity)
    turns_in_place: bool = False  #: turns to face its target before driving (physics fidelity)
    description: str = ""

    def __post_init__(self) -> None:
        for q in (self.quality_low, self.quality_auto, self.quality_high):
            if q not in QUALITIES:
                raise ValueError(f"robot type {self.name}: unknown quality '{q}' (known: {', '.join(QUALITIES)})")
        if min(self.speed_low, self.speed_auto, self.speed_high) <= 0:
            raise ValueError(f"robot type {self.name}: speeds must be positive")

    def speed(self, tier: int | None) -> float:
        """Speed when co-controlled by an operator of ``tier`` (0 low, 1 medium, 2 high) or alone (None)."""
        return (self.speed_low, self.speed_auto, self.speed_high)[1 if tier is None else tier]

    def quality(self, tier: int | None) -> str:
        """Image quality when co-captured by an operator of ``tier`` or alone (None)."""
        return (self.quality_low, self.quality_auto, self.quality_high)[1 if tier is None else tier]
