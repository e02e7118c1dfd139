"""The scenario generator of docs/model.md §2.2: one context from one seeded numpy Generator.

Draw order (fixed, so a seed means the same context everywhere): the size level (only where the
setting has a range); human cognitive tiers, their values, skill tiers, their values; robot types;
POI coordinates (x, y per POI); difficulties.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from aehrl_core.domain.context import DIFFICULTIES, Context, Human, Robot, Task

# tier ranges; open ends are nudged inside so a draw never lands on a boundary of another tier
_LO = np.array([np.nextafter(0.0, 1.0), math.pi / 12, np.nextafter(math.pi / 6, 1.0)])
_HI = np.array([math.pi / 12, math.pi / 6, math.pi / 4])


def _attribute(rng: np.random.Generator, k: int) -> np.ndarray:
    tiers = rng.integers(0, 3, size=k)
    return rng.uniform(_LO[tiers], _HI[tiers])


def team_sizes(rng: np.random.Generator, counts: dict[str, int | tuple[int, int]]) -> dict[str, int]:
    """One context's counts: a fixed count as it is; every ``(min, max)`` range from one draw, the size level ``l``
    uniform in ``0 .. L-1`` (``L``: the number of values of the narrowest range), each ranged count then
    ``min + round(l (max - min) / (L - 1))``, halves up. No range, no draw."""
    ranged = [c for c in counts.values() if isinstance(c, tuple)]
    if not ranged:
        return dict(counts)
    levels = min(hi - lo for lo, hi in ranged) + 1
    level = int(rng.integers(0, levels))
    return {name: c if not isinstance(c, tuple) else
            c[0] + (2 * level * (c[1] - c[0]) + levels - 1) // (2 * (levels - 1)) for name, c in counts.items()}


def generate_context(rng: np.random.Generator, *, humans: int, robots: int, tasks: int,
                     area: tuple[float, float], robot_types: Sequence[str]) -> Context:
    """A context with ids ``H1..Hk``, ``R1..Ri``, ``T1..Tj`` and the base at the area centre."""
    cognitive = _attribute(rng, humans)
    skill = _attribute(rng, humans)
    types = rng.integers(0, len(robot_types), size=robots)
    w, h = area
    xy = rng.uniform(0.0, 1.0, size=(tasks, 2)) * np.array([w, h])
    difficulty = rng.integers(0, 3, size=tasks)
    base = (w / 2.0, h / 2.0)
    seen = {base}
    for n in range(tasks):  # coincidences have probability ~0; redraw to keep the contract anyway
        while (xy[n, 0], xy[n, 1]) in seen:
            xy[n] = rng.uniform(0.0, 1.0, size=2) * np.array([w, h])
        seen.add((xy[n, 0], xy[n, 1]))
    return Context.model_construct(
        area=(float(w), float(h)), base=base,
        humans=[Human.model_construct(id=f"H{n + 1}", cognitive=float(cognitive[n]), skill=float(skill[n]))
                for n in range(humans)],
        robots=[Robot.model_construct(id=f"R{n + 1}", type=robot_types[types[n]]) for n in range(robots)],
        tasks=[Task.model_construct(id=f"T{n + 1}", x=float(xy[n, 0]), y=float(xy[n, 1]),
                                    difficulty=DIFFICULTIES[difficulty[n]]) for n in range(tasks)],
    )
