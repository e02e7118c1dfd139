"""An upper bound on a context's expected score, whatever the plan.

A POI's success probability can never exceed what the team could give it under ideal conditions:
the best image quality a robot present can capture (alone, or co-captured by an operator of a tier
present), then the best classifier of that image -- the robot's detector (``P_rc``), or a human with
no fatigue, the workload factor at its peak and no queue (the human model's ``ceiling``). So

    bound = sum over POIs of points * (2 P_best - 1),

with ``P_best`` the maximum over every (robot, capture, classifier) combination present. A lower
quality means a longer ``t_bar`` and so a different ``F_s``: every combination is tried, not just
the best quality.

With a deadline ``D`` (classifications ending after it score 0) a combination counts only if it can
finish in time at best: the robot flies straight from the base to the POI at its fastest speed
(auto or with the fastest operator tier present), captures for 10 s, and the classification takes
nothing (onboard) or ``t_bar`` (a human). A POI no combination fits contributes 0, and since a plan
may always score a POI 0 by finishing it late, no POI contributes less than 0.
"""

from __future__ import annotations

from collections.abc import Callable

from aehrl_surveillance.robots import CAPTURE_S, P_RC, T_BAR
from aehrl_surveillance.simulator import CompiledContext

AUTO = 1  #: the column of "no human" in a robot's (low, auto, high) speed and quality tables


def _robot_options(c: CompiledContext) -> list[tuple[float, frozenset[int]]]:
    """Per robot: its top speed and the image qualities it can capture, with the operator tiers present."""
    columns = {AUTO} | set(c.operator_tier)  # auto, and operator tier t reads column t
    return [(max(c.speeds[r][m] for m in columns), frozenset(c.qualities[r][m] for m in columns))
            for r in range(len(c.speeds))]


def best_human(c: CompiledContext, ceiling: Callable[[int, float], float]) -> list[list[float]]:
    """``[quality][difficulty]``: the best ceiling of any human of the team on that job (``t_bar``)."""
    humans = range(len(c.operator_tier))
    return [[max(ceiling(h, t_bar) for h in humans) for t_bar in row] for row in T_BAR]


def upper_bound(c: CompiledContext, ceiling: Callable[[int, float], float], deadline: float | None = None,
                *, slack_m: float = 0.0) -> float:
    """The bound of the module docstring for one compiled context.

    ``ceiling(h, t_bar)`` is human ``h``'s best success probability on a job of ``t_bar`` seconds;
    ``slack_m`` shortens each POI's distance from the base (the physics fidelity arrives within its
    tolerance of the target).
    """
    onboard, human = P_RC, best_human(c, ceiling)
    robots = set(_robot_options(c))
    total = 0.0
    if deadline is None:
        qualities = set().union(*(qs for _, qs in robots))
        best = [max(max(onboard[q][d], human[q][d]) for q in qualities) for d in range(len(T_BAR[0]))]
        for t, d in enumerate(c.difficulty):
            total += c.points[t] * (2.0 * best[d] - 1.0)
        return total
    base = c.base
    for t, d in enumerate(c.difficulty):
        distance = max(0.0, c.dist[base][t] - slack_m)
        p = None
        for speed, qualities in robots:
            captured = distance / speed + CAPTURE_S
            for q in qualities:
                if captured <= deadline:
                    p = onboard[q][d] if p is None else max(p, onboard[q][d])
                if captured + T_BAR[q][d] <= deadline:
                    p = human[q][d] if p is None else max(p, human[q][d])
        if p is not None:
            total += max(0.0, c.points[t] * (2.0 * p - 1.0))
    return total
