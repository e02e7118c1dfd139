"""Per-entity input features of the networks (docs/model.md §6.1), as float32 arrays.

- human  (k, 8): sin h_c, sin h_s, cognitive-tier one-hot (3), skill-tier one-hot (3)
- robot  (i, n_types + 6): type one-hot over the scenario's ``robot_types``, speed when co-driven
  low / alone / high (over 22 m/s), image quality low / alone / high (index over 3)
- task   (j, 7): x / width, y / height, distance to base / max(area), difficulty one-hot (3), points / 35

Ids never enter: they are labels, and renaming them leaves every feature unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from aehrl_core.domain.context import DIFFICULTIES, Context, tier_of
from aehrl_core.domain.robots import QUALITIES, RobotType
from aehrl_surveillance.robots import POINTS

HUMAN_DIM = 8
TASK_DIM = 7
SPEED_SCALE = 22.0
POINTS_SCALE = 35.0


def robot_dim(robot_types: Sequence[str]) -> int:
    return len(robot_types) + 6


def human_features(context: Context) -> np.ndarray:
    out = np.zeros((len(context.humans), HUMAN_DIM), dtype=np.float32)
    for n, h in enumerate(context.humans):
        out[n, 0] = math.sin(h.cognitive)
        out[n, 1] = math.sin(h.skill)
        out[n, 2 + tier_of(h.cognitive)] = 1.0
        out[n, 5 + tier_of(h.skill)] = 1.0
    return out


def robot_features(context: Context, types: dict[str, RobotType], robot_types: Sequence[str]) -> np.ndarray:
    out = np.zeros((len(context.robots), robot_dim(robot_types)), dtype=np.float32)
    q = {name: n for n, name in enumerate(QUALITIES)}
    m = len(robot_types)
    for n, r in enumerate(context.robots):
        if r.type in robot_types:
            out[n, robot_types.index(r.type)] = 1.0
        t = types[r.type]
        out[n, m:m + 3] = np.array([t.speed_low, t.speed_auto, t.speed_high]) / SPEED_SCALE
        out[n, m + 3:m + 6] = np.array([q[t.quality_low], q[t.quality_auto], q[t.quality_high]]) / (len(QUALITIES) - 1)
    return out


def task_features(context: Context) -> np.ndarray:
    w, h = context.area
    bx, by = context.base
    scale = max(w, h)
    out = np.zeros((len(context.tasks), TASK_DIM), dtype=np.float32)
    for n, t in enumerate(context.tasks):
        out[n, 0] = t.x / w
        out[n, 1] = t.y / h
        out[n, 2] = math.hypot(t.x - bx, t.y - by) / scale
        out[n, 3 + DIFFICULTIES.index(t.difficulty)] = 1.0
        out[n, 6] = POINTS[t.difficulty] / POINTS_SCALE
    return out
