"""One inspection context from one seeded numpy Generator: inspectors, drones, and pylons along power lines.

Draw order (fixed, so a seed means the same context everywhere): per inspector a skill tier and value, then a
cognitive tier and value; per drone its type; per line a point and a direction; per pylon its difficulty.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from aehrl_core.domain.context import Context, Human, Robot, Task
from aehrl_inspection.drones import DIFFICULTIES

#: an attribute's tier ranges inside (0, pi/4), the engine's tiers (``aehrl_core.domain.context.tier_of``)
_LO = np.array([np.nextafter(0.0, 1.0), math.pi / 12, np.nextafter(math.pi / 6, 1.0)])
_HI = np.array([math.pi / 12, math.pi / 6, math.pi / 4])
#: how often a pylon is easy, medium or hard to judge
DIFFICULTY_SHARES = (0.5, 0.3, 0.2)


def _attribute(rng: np.random.Generator, k: int) -> np.ndarray:
    tiers = rng.integers(0, 3, size=k)
    return rng.uniform(_LO[tiers], _HI[tiers])


def _chord(point: np.ndarray, angle: float, w: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """The two ends of the straight line through ``point`` at ``angle`` where it leaves the area."""
    d = np.array([math.cos(angle), math.sin(angle)])
    low, high = -math.inf, math.inf
    for axis, size in ((0, w), (1, h)):
        if abs(d[axis]) > 1e-12:
            a, b = sorted(((0.0 - point[axis]) / d[axis], (size - point[axis]) / d[axis]))
            low, high = max(low, a), min(high, b)
    return point + low * d, point + high * d


def pylon_positions(rng: np.random.Generator, count: int, lines: int, area: tuple[float, float],
                    base: tuple[float, float]) -> np.ndarray:
    """``(count, 2)`` positions: the pylons split over ``lines`` straight power lines across the area, evenly
    spaced along each (a line whose pylons would meet the base or another pylon is drawn again)."""
    w, h = area
    per_line = [count // lines + (n < count % lines) for n in range(lines)]
    seen = {base}
    out = []
    for n in per_line:
        while True:
            start, end = _chord(rng.uniform(0.0, 1.0, size=2) * np.array([w, h]), float(rng.uniform(0.0, math.pi)),
                                w, h)
            xy = [start + (m + 0.5) / n * (end - start) for m in range(n)]
            keys = {(float(x), float(y)) for x, y in xy}
            if len(keys) == n and not keys & seen:
                break
        seen |= keys
        out.extend(xy)
    return np.array(out).reshape(count, 2)


def generate_context(rng: np.random.Generator, *, inspectors: int, drones: int, pylons: int, lines: int,
                     area: tuple[float, float], drone_types: Sequence[str]) -> Context:
    """A context with ids ``I1..Ik`` (inspectors), ``D1..Di`` (drones), ``P1..Pj`` (pylons), the base at the centre."""
    skill = _attribute(rng, inspectors)
    cognitive = _attribute(rng, inspectors)
    types = rng.integers(0, len(drone_types), size=drones)
    w, h = area
    base = (w / 2.0, h / 2.0)
    xy = pylon_positions(rng, pylons, lines, area, base)
    difficulty = rng.choice(3, size=pylons, p=DIFFICULTY_SHARES)
    return Context.model_validate({
        "area": (float(w), float(h)), "base": base,
        "humans": [Human(id=f"I{n + 1}", cognitive=float(cognitive[n]), skill=float(skill[n]))
                   for n in range(inspectors)],
        "robots": [Robot(id=f"D{n + 1}", type=drone_types[types[n]]) for n in range(drones)],
        "tasks": [Task(id=f"P{n + 1}", x=float(xy[n, 0]), y=float(xy[n, 1]), difficulty=DIFFICULTIES[difficulty[n]])
                  for n in range(pylons)]})
