"""The mission, simulated exactly: drones fly their pylons, film each one, and the footage is reviewed.

A drone leaves the base at time 0 and flies its pylons in route order at its cruise speed (the route the plan
gives, else nearest neighbour from the base). Before each leg it checks its battery: when the leg and the flight
home from that pylon would take it past its ``range_m``, it flies home instead and the pylons left on its route
are not inspected. At a pylon it films for its type's ``film_s``; the footage is then ready.

Footage reviewed ``onboard`` is judged at once by the drone's detector (``ONBOARD_P``). An inspector reviews one
pylon at a time, in the order the footage becomes ready (ties: the pylon listed first), each for ``review_s`` of
its difficulty times the inspector's ``PACE``; the call is right with ``HUMAN_P`` of their skill tier. A pylon
scores its points times the probability of a right call, and nothing when its review ends after ``report_s``
(the repair crews are sent out then) or no drone reached it. The makespan is the last drone home or the last
review done, whichever is later.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aehrl_core.domain.context import Context, tier_of
from aehrl_core.domain.robots import RobotType
from aehrl_core.domain.scenario import Expected
from aehrl_inspection.drones import DIFFICULTIES, HUMAN_P, ONBOARD_P, PACE, POINTS


@dataclass(frozen=True)
class Compiled:
    """What the simulation needs of a context, computed once. Index 0 of ``xy`` is the base, pylon ``t`` is
    ``t + 1``; per drone its speed, range and film time; per inspector its accuracy and review time per difficulty."""

    total_points: float
    xy: np.ndarray  #: (j + 1, 2)
    difficulty: tuple[int, ...]  #: per pylon, 0 easy .. 2 hard
    points: tuple[float, ...]
    speed: tuple[float, ...]
    range_m: tuple[float, ...]
    film_s: tuple[float, ...]
    human_p: tuple[tuple[float, ...], ...]  #: (k, 3)
    review_s: tuple[tuple[float, ...], ...]  #: (k, 3)
    report_s: float | None

    def distance(self, a: int, b: int) -> float:
        return float(math.dist(self.xy[a], self.xy[b]))


def compile_context(context: Context, drone_types: dict[str, RobotType], range_m: dict[str, float],
                    film_s: dict[str, float], review_s: dict[str, float], report_s: float | None) -> Compiled:
    difficulty = tuple(DIFFICULTIES.index(t.difficulty) for t in context.tasks)
    points = tuple(POINTS[d] for d in difficulty)
    types = [r.type for r in context.robots]
    return Compiled(
        total_points=float(sum(points)),
        xy=np.array([context.base, *((t.x, t.y) for t in context.tasks)], dtype=float),
        difficulty=difficulty, points=points,
        speed=tuple(drone_types[t].speed_auto for t in types),
        range_m=tuple(range_m[t] for t in types), film_s=tuple(film_s[t] for t in types),
        human_p=tuple(HUMAN_P[tier_of(h.skill)] for h in context.humans),
        review_s=tuple(tuple(review_s[d] * PACE[tier_of(h.cognitive)] for d in DIFFICULTIES) for h in context.humans),
        report_s=report_s)


def nearest_neighbour(compiled: Compiled, pylons: Sequence[int]) -> list[int]:
    """The pylons in nearest-neighbour order from the base (ties: the pylon listed first)."""
    left, here, route = sorted(pylons), -1, []
    while left:
        nxt = min(left, key=lambda t: (compiled.distance(here + 1, t + 1), t))
        left.remove(nxt)
        route.append(nxt)
        here = nxt
    return route


def routes_for(compiled: Compiled, robot: Sequence[int], given: Sequence[Sequence[int] | None] | None = None
               ) -> list[list[int]]:
    """Per drone its pylons in visiting order: the given route, else nearest neighbour."""
    mine: list[list[int]] = [[] for _ in compiled.speed]
    for t, r in enumerate(robot):
        mine[int(r)].append(t)
    return [list(given[r]) if given is not None and given[r] is not None else nearest_neighbour(compiled, tasks)
            for r, tasks in enumerate(mine)]


@dataclass(frozen=True)
class Flight:
    """Where the drones went: per pylon its arrival and footage-ready time (None: not reached), per drone its
    return time and the pylons it reached in order."""

    arrive: tuple[float | None, ...]
    ready: tuple[float | None, ...]
    home: tuple[float, ...]
    visited: tuple[tuple[int, ...], ...]


def fly(compiled: Compiled, routes: Sequence[Sequence[int]]) -> Flight:
    """Each drone along its route until its battery says fly home (module docstring)."""
    j = len(compiled.points)
    arrive: list[float | None] = [None] * j
    ready: list[float | None] = [None] * j
    home, visited = [], []
    for r, route in enumerate(routes):
        here, flown, t, seen = 0, 0.0, 0.0, []
        for task in route:
            leg, back = compiled.distance(here, task + 1), compiled.distance(task + 1, 0)
            if flown + leg + back > compiled.range_m[r]:
                break
            flown += leg
            t += leg / compiled.speed[r]
            arrive[task] = t
            t += compiled.film_s[r]
            ready[task] = t
            here = task + 1
            seen.append(task)
        home.append(t + compiled.distance(here, 0) / compiled.speed[r])
        visited.append(tuple(seen))
    return Flight(tuple(arrive), tuple(ready), tuple(home), tuple(visited))


@dataclass(frozen=True)
class Reviews:
    """Per pylon the review's start, end and probability of a right call (None where no drone reached it), and
    per inspector the pylons it reviewed as ``(start, end, pylon)``."""

    start: tuple[float | None, ...]
    end: tuple[float | None, ...]
    p: tuple[float, ...]
    busy: tuple[tuple[tuple[float, float, int], ...], ...]


def review(compiled: Compiled, flight: Flight, detect: Sequence[int]) -> Reviews:
    """Every reached pylon's review (``detect``: 0 onboard, ``h + 1`` inspector ``h``); an inspector's queue is
    first come, first served."""
    j = len(compiled.points)
    start: list[float | None] = [None] * j
    end: list[float | None] = [None] * j
    p = [0.0] * j
    free = [0.0] * len(compiled.human_p)
    busy: list[list[tuple[float, float, int]]] = [[] for _ in compiled.human_p]
    for t in sorted((t for t in range(j) if flight.ready[t] is not None), key=lambda t: (flight.ready[t], t)):
        d, ready = compiled.difficulty[t], flight.ready[t]
        if detect[t] == 0:
            start[t], end[t], p[t] = ready, ready, ONBOARD_P[d]
            continue
        h = int(detect[t]) - 1
        start[t] = max(ready, free[h])
        end[t] = free[h] = start[t] + compiled.review_s[h][d]
        p[t] = compiled.human_p[h][d]
        busy[h].append((start[t], end[t], t))
    return Reviews(tuple(start), tuple(end), tuple(p), tuple(tuple(b) for b in busy))


def scored(compiled: Compiled, reviews: Reviews) -> list[bool]:
    """Per pylon: reviewed, and by the report time."""
    limit = math.inf if compiled.report_s is None else compiled.report_s
    return [e is not None and e <= limit for e in reviews.end]


def outcome(compiled: Compiled, choice, routes=None) -> tuple[Flight, Reviews]:
    """The flight and the reviews of one plan in index arrays (the IndexedPlan convention)."""
    flight = fly(compiled, routes_for(compiled, np.asarray(choice["robot"]).tolist(), routes))
    return flight, review(compiled, flight, np.asarray(choice["detect"]).tolist())


def expected(compiled: Compiled, flight: Flight, reviews: Reviews) -> Expected:
    """The expected score (points times the chance of a right call over the pylons scored in time) and makespan."""
    score = sum(pts * p for pts, p, ok in zip(compiled.points, reviews.p, scored(compiled, reviews)) if ok)
    ends = [e for e in reviews.end if e is not None]
    return Expected(float(score), float(max([*flight.home, *ends], default=0.0)))
