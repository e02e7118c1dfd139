"""Route planners: the order in which a robot visits its tasks when the plan gives none."""

from __future__ import annotations

from collections.abc import Sequence


def nearest_neighbour(dist: Sequence[Sequence[float]], tasks: Sequence[int], base: int) -> list[int]:
    """Greedy nearest neighbour from the base; ties go to the task listed first in the context.

    ``dist`` is the ``(j+1, j+1)`` distance table with the base at index ``base``; ``tasks`` are
    the robot's task indices (any order). Returns them in visiting order.
    """
    left = sorted(tasks)
    route: list[int] = []
    here = base
    while left:
        row = dist[here]
        best = 0
        best_d = row[left[0]]
        for n in range(1, len(left)):
            d = row[left[n]]
            if d < best_d:
                best, best_d = n, d
        here = left.pop(best)
        route.append(here)
    return route
