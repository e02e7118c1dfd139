"""A context: one scenario instance (docs/model.md §2.1) -- the team, the tasks, the area.

Positions in metres, angles in radians. Validation is strict and structural; cross-field
rules (unique ids, POIs inside the area and apart from each other and the base, known robot
types) raise errors that point at the offending key.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ValidationInfo, field_validator, model_validator

from aehrl_core.domain.base import Id, Pair, StrictModel
from aehrl_core.errors import LocatedValueError
from aehrl_core.plugins import nearest

QUARTER_PI = math.pi / 4
#: reserved decision values, never entity ids
RESERVED_IDS = ("auto", "onboard")
DIFFICULTIES = ("easy", "medium", "hard")
Difficulty = Literal["easy", "medium", "hard"]


def tier_of(value: float) -> int:
    """Tier of a ``cognitive`` or ``skill`` value: 0 low (0, pi/12), 1 medium [pi/12, pi/6], 2 high."""
    if value < math.pi / 12:
        return 0
    if value <= math.pi / 6:
        return 1
    return 2


class Human(StrictModel):
    id: Id
    cognitive: float  #: h_c in (0, pi/4)
    skill: float  #: h_s in (0, pi/4); its tier is the operator tier

    @field_validator("cognitive", "skill")
    @classmethod
    def _in_open_quarter_pi(cls, value: float) -> float:
        if not 0.0 < value < QUARTER_PI:
            raise ValueError(f"must be in (0, pi/4) = (0, {QUARTER_PI:.6f})")
        return value


class Robot(StrictModel):
    id: Id
    type: str

    @field_validator("type")
    @classmethod
    def _known_type(cls, value: str, info: ValidationInfo) -> str:
        known = (info.context or {}).get("robot_types")
        if known is not None and value not in known:
            raise ValueError(f"unknown robot type '{value}'{nearest(value, sorted(known))} "
                             f"(known: {', '.join(sorted(known))})")
        return value


class Task(StrictModel):
    id: Id
    x: float
    y: float
    difficulty: Difficulty


class Context(StrictModel):
    """The team and the mission. Entities keep their listed order (it breaks ties, docs/model.md §4.3)."""

    area: Pair
    base: Pair
    humans: list[Human]
    robots: list[Robot]
    tasks: list[Task]

    @model_validator(mode="after")
    def _cross_checks(self) -> Context:
        w, h = self.area
        if not (w > 0 and h > 0):
            raise LocatedValueError(("area",), f"must be two positive lengths, got {list(self.area)}")
        if not self.humans:
            raise LocatedValueError(("humans",), "at least one human is needed")
        if not self.robots:
            raise LocatedValueError(("robots",), "at least one robot is needed")
        if not self.tasks:
            raise LocatedValueError(("tasks",), "at least one task is needed")
        first: dict[str, tuple[str, int]] = {}
        for kind in ("humans", "robots", "tasks"):
            for i, entity in enumerate(getattr(self, kind)):
                if entity.id in RESERVED_IDS:
                    raise LocatedValueError((kind, i, "id"), f"'{entity.id}' is reserved for decisions")
                if entity.id in first:
                    k, j = first[entity.id]
                    raise LocatedValueError((kind, i, "id"), f"duplicate id '{entity.id}' (first at {k}[{j}])")
                first[entity.id] = (kind, i)
        bx, by = self.base
        if not (0 <= bx <= w and 0 <= by <= h):
            raise LocatedValueError(("base",), f"outside the area [0, {w}] x [0, {h}]")
        seen: dict[tuple[float, float], int] = {}
        for i, t in enumerate(self.tasks):
            if not (0 <= t.x <= w and 0 <= t.y <= h):
                raise LocatedValueError(("tasks", i), f"task {t.id} at ({t.x}, {t.y}) is outside the area [0, {w}] x [0, {h}]")
            if (t.x, t.y) == (bx, by):
                raise LocatedValueError(("tasks", i), f"task {t.id} coincides with the base (zero-length leg)")
            if (t.x, t.y) in seen:
                raise LocatedValueError(("tasks", i), f"task {t.id} coincides with task {self.tasks[seen[t.x, t.y]].id} (zero-length leg)")
            seen[t.x, t.y] = i
        return self

    def sizes(self) -> tuple[int, int, int]:
        """``(k humans, i robots, j tasks)``."""
        return len(self.humans), len(self.robots), len(self.tasks)
