"""The discrete-event mission simulator (docs/model.md §4).

Humans are FIFO single servers. Because a queue is served strictly in request order
(time, then robot index, then position in that robot's route), processing every request in
that global order gives each one its start ``max(request time, human free)`` directly (a
Lindley recursion per human) -- no event list of completions is needed, and the result is
docs/model.md's event semantics exactly: every request of an instant is queued before anyone picks.

Leg durations come in precomputed per robot (kinematic: distance / speed; the physics
fidelity measures them in a pymunk world), so one event loop serves both fidelities.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from aehrl_core.domain.context import Context, tier_of
from aehrl_core.domain.robots import QUALITIES, RobotType
from aehrl_surveillance.human import SuccessFn
from aehrl_surveillance.robots import CAPTURE_S, DIFFICULTY_INDEX, P_RC, POINTS, T_BAR

NAV, CAPTURE, DETECT = 0, 1, 2
KIND_NAMES = ("nav", "capture", "classify")


@dataclass
class CompiledContext:
    """A context as flat lists for the event loop (built once, simulated many times)."""

    context: Context
    dist: list[list[float]]  #: (j+1, j+1), index j is the base
    difficulty: list[int]
    points: list[float]
    speeds: list[tuple[float, float, float]]  #: per robot (low, auto, high)
    qualities: list[tuple[int, int, int]]  #: per robot quality index (low, auto, high)
    robot_types: list[RobotType]
    operator_tier: list[int]  #: per human, tier of skill
    success: SuccessFn
    total_points: float

    @property
    def base(self) -> int:
        return len(self.difficulty)


def compile_context(context: Context, robot_types: dict[str, RobotType], success: SuccessFn) -> CompiledContext:
    xy = np.array([[t.x, t.y] for t in context.tasks] + [list(context.base)], dtype=float)
    diff = xy[:, None, :] - xy[None, :, :]
    dist = np.sqrt((diff * diff).sum(-1)).tolist()
    types = [robot_types[r.type] for r in context.robots]
    q = {name: n for n, name in enumerate(QUALITIES)}
    difficulty = [DIFFICULTY_INDEX[t.difficulty] for t in context.tasks]
    points = [POINTS[t.difficulty] for t in context.tasks]
    return CompiledContext(
        context=context, dist=dist, difficulty=difficulty, points=points,
        speeds=[(t.speed_low, t.speed_auto, t.speed_high) for t in types],
        qualities=[(q[t.quality_low], q[t.quality_auto], q[t.quality_high]) for t in types],
        robot_types=types, operator_tier=[tier_of(h.skill) for h in context.humans],
        success=success, total_points=float(sum(points)))


@dataclass
class Outcome:
    """Raw result of one simulation, per task in context order."""

    p: list[float]
    makespan: float
    arrive: list[float] | None = None
    capture_end: list[float] | None = None
    start: list[float] | None = None
    end: list[float] | None = None
    quality: list[int] | None = None
    busy: list[list[tuple[float, float, int, int]]] | None = None  #: per human (start, end, kind, task)
    robot_end: list[float] = field(default_factory=list)


def kinematic_legs(c: CompiledContext, routes: Sequence[Sequence[int]], nav: Sequence[int]) -> list[list[float]]:
    """Leg durations per robot: to each POI of its route (speed by ``nav``), then back at auto speed."""
    legs = []
    dist, base, tiers = c.dist, c.base, c.operator_tier
    for r, route in enumerate(routes):
        speeds = c.speeds[r]
        here = base
        out = []
        for t in route:
            h = nav[t]
            out.append(dist[here][t] / speeds[1 if h < 0 else tiers[h]])
            here = t
        out.append(dist[here][base] / speeds[1] if route else 0.0)
        legs.append(out)
    return legs


def run_events(c: CompiledContext, routes: Sequence[Sequence[int]], legs: Sequence[Sequence[float]],
               nav: Sequence[int], capture: Sequence[int], detect: Sequence[int],
               *, record: bool = False) -> Outcome:
    """Simulate one plan. ``nav``/``capture``/``detect`` hold a human index per task, -1 for auto/onboard."""
    k = len(c.operator_tier)
    j = len(c.difficulty)
    tiers, quals, diff, success = c.operator_tier, c.qualities, c.difficulty, c.success
    free = [0.0] * k
    starts: list[list[float]] = [[] for _ in range(k)]
    ends: list[list[float]] = [[] for _ in range(k)]
    busy_total = [0.0] * k
    p = [0.0] * j
    qual = [0] * j  # image quality of each captured task, read when its classification starts
    job_end = 0.0
    robot_end = [0.0] * len(routes)
    if record:
        arrive, cap_end, c_start, c_end, quality = [0.0] * j, [0.0] * j, [0.0] * j, [0.0] * j, [0] * j
        busy: list[list[tuple[float, float, int, int]]] = [[] for _ in range(k)]
    heap: list[tuple[float, int, int, int]] = []
    push = heapq.heappush

    def advance(r: int, pos: int, phase: int, t: float, q: int) -> None:
        """Move robot ``r`` on from ``phase`` at route position ``pos`` until it must wait for a human."""
        nonlocal job_end
        route = routes[r]
        leg = legs[r]
        n = len(route)
        while True:
            if phase == 0:  # navigate to route[pos]
                if pos == n:
                    robot_end[r] = t + leg[n]
                    return
                task = route[pos]
                if nav[task] >= 0:
                    push(heap, (t, r, pos, NAV))
                    return
                t += leg[pos]
                phase = 1
            task = route[pos]
            if phase == 1:  # arrived: capture
                if record:
                    arrive[task] = t
                if capture[task] >= 0:
                    push(heap, (t, r, pos, CAPTURE))
                    return
                t += CAPTURE_S
                q = quals[r][1]
            # phase 2: captured at t with quality q -> detect, move on
            if record:
                cap_end[task] = t
                quality[task] = q
            h = detect[task]
            if h >= 0:
                push(heap, (t, r, pos, DETECT))
                qual[task] = q
            else:
                p[task] = P_RC[q][diff[task]]
                if record:
                    c_start[task] = c_end[task] = t
                if t > job_end:
                    job_end = t
            pos += 1
            phase = 0

    for r, route in enumerate(routes):
        if route:
            advance(r, 0, 0, 0.0, 0)

    pop = heapq.heappop
    while heap:
        t, r, pos, kind = pop(heap)
        task = routes[r][pos]
        if kind == NAV:
            h = nav[task]
            s = free[h] if free[h] > t else t
            e = s + legs[r][pos]
        elif kind == CAPTURE:
            h = capture[task]
            s = free[h] if free[h] > t else t
            e = s + CAPTURE_S
        else:
            h = detect[task]
            s = free[h] if free[h] > t else t
            t_bar = T_BAR[qual[task]][diff[task]]
            p[task] = success(h, s, starts[h], ends[h], busy_total[h], t_bar)
            e = s + t_bar
            if e > job_end:
                job_end = e
            if record:
                c_start[task], c_end[task] = s, e
        free[h] = e
        starts[h].append(s)
        ends[h].append(e)
        busy_total[h] += e - s
        if record:
            busy[h].append((s, e, kind, task))
        if kind == NAV:
            advance(r, pos, 1, e, 0)
        elif kind == CAPTURE:
            advance(r, pos, 2, e, quals[r][tiers[h]])

    makespan = max(job_end, max(robot_end, default=0.0))
    if not record:
        return Outcome(p=p, makespan=makespan, robot_end=robot_end)
    return Outcome(p=p, makespan=makespan, arrive=arrive, capture_end=cap_end, start=c_start, end=c_end,
                   quality=quality, busy=busy, robot_end=robot_end)


def expected_score(c: CompiledContext, p: Sequence[float], end: Sequence[float] | None = None,
                   deadline: float | None = None) -> float:
    """Sum over POIs of ``points (2P - 1)``; tasks whose classification ends after the deadline score 0."""
    pts = c.points
    if deadline is None:
        return math.fsum(pts[n] * (2.0 * p[n] - 1.0) for n in range(len(p)))
    assert end is not None
    return math.fsum(pts[n] * (2.0 * p[n] - 1.0) for n in range(len(p)) if end[n] <= deadline)
