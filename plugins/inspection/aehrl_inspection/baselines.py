"""``sectors``: the mission's hand-written heuristic, a baseline to beat (``aehrl baseline sectors``).

Drones: the pylons sorted by their bearing from the base are cut into one run of neighbours per drone, each run's
length in proportion to the drone's range. Reviews: in the order the footage is ready, each pylon goes to the
inspector with the best call on it who still finishes by the report time (the one who finishes first among
equals), and stays onboard where the detector calls it as well or no inspector finishes in time.

A baseline is registered under one name for every scenario, so a mission's own baselines are named after what
they do, never ``greedy`` or ``local_search`` (the surveillance plugin's), and refuse a scenario they cannot plan.
"""

from __future__ import annotations

import math

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.errors import ArgumentError
from aehrl_inspection import simulator as sim
from aehrl_inspection.drones import ONBOARD_P
from aehrl_inspection.scenario import InspectionScenario


def sector_drones(compiled: sim.Compiled) -> list[int]:
    """Per pylon its drone: contiguous runs of bearing, sized by range."""
    j = len(compiled.points)
    bearing = [math.atan2(*(compiled.xy[t + 1] - compiled.xy[0])[::-1]) for t in range(j)]
    order = sorted(range(j), key=lambda t: (bearing[t], t))
    share = np.cumsum(compiled.range_m) / sum(compiled.range_m)
    robot = [0] * j
    for n, t in enumerate(order):
        robot[t] = int(np.searchsorted(share, (n + 0.5) / j))
    return robot


def first_come_reviews(compiled: sim.Compiled, flight: sim.Flight) -> list[int]:
    """Per pylon its reviewer (0 onboard, ``h + 1`` inspector ``h``), chosen in the order the footage is ready."""
    j = len(compiled.points)
    limit = math.inf if compiled.report_s is None else compiled.report_s
    free = [0.0] * len(compiled.human_p)
    detect = [0] * j
    for t in sorted((t for t in range(j) if flight.ready[t] is not None), key=lambda t: (flight.ready[t], t)):
        d = compiled.difficulty[t]
        ends = [max(flight.ready[t], free[h]) + compiled.review_s[h][d] for h in range(len(free))]
        fits = [h for h in range(len(free)) if ends[h] <= limit and compiled.human_p[h][d] > ONBOARD_P[d]]
        if fits:
            h = max(fits, key=lambda h: (compiled.human_p[h][d], -ends[h]))
            free[h] = ends[h]
            detect[t] = h + 1
    return detect


def sectors(scenario, context: Context, *, seed: int = 0, budget: int | None = None) -> Plan:
    """The plan of the module docstring; ``seed`` and ``budget`` are unused (it makes one plan, deterministically)."""
    del seed, budget
    if not isinstance(scenario, InspectionScenario):
        raise ArgumentError(f"the sectors baseline plans inspection scenarios, not '{scenario.config.type}' ones")
    compiled = scenario.compile(context)
    robot = sector_drones(compiled)
    flight = sim.fly(compiled, sim.routes_for(compiled, robot))
    return scenario.plan_from_indices(context, {"robot": robot, "detect": first_come_reviews(compiled, flight)})
