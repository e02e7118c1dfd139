"""What the surveillance baselines read off a compiled context: the team's strengths and tiers, its robots and the
geometry (:class:`Team`), and the index arrays they build (:data:`FIELDS`, :data:`Choice`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from aehrl_surveillance.simulator import CompiledContext, Outcome

FIELDS = ("robot", "nav", "capture", "detect")
RoutePlanner = Callable[[Sequence[Sequence[float]], Sequence[int], int], list[int]]
Choice = dict[str, np.ndarray]  #: index arrays per field (the IndexedPlan convention)
LO, HO = 0, 2  #: operator tiers


class Team:
    """What the heuristics read off a compiled context: strengths, tiers, robots, geometry."""

    def __init__(self, compiled: CompiledContext, scenario) -> None:
        self.c, self.scenario = compiled, scenario
        self.route_planner: RoutePlanner = scenario.route_planner
        self.deadline: float | None = scenario.config.deadline_s  #: classifications ending later score 0
        ctx = compiled.context
        self.k, self.i, self.j = len(ctx.humans), len(ctx.robots), len(ctx.tasks)
        self.tier = np.array(compiled.operator_tier)
        self.diff = np.array(compiled.difficulty)
        self.points = np.array(compiled.points)
        self.xy = np.array([[t.x, t.y] for t in ctx.tasks], dtype=float)
        self.base_xy = np.asarray(ctx.base, dtype=float)
        #: classification strength: P - 1/2 at full factors, for a mid-length job
        self.strength = np.array([self.p_human(h, 60.0, 0.0, 0.0) - 0.5 for h in range(self.k)])
        self.by_strength = np.argsort(-self.strength, kind="stable")
        self.memo: dict = {}  #: detections already worked out, by (quality, pace, capturer)

    def p_human(self, h: int, t_bar: float, start: float, load: float, pace: float = 0.55) -> float:
        """The human model's P for a job of ``t_bar`` starting at ``start`` after ``load`` busy seconds, paced."""
        s = max(start, 300.0)
        return self.c.success(h, s, [s - 300.0 * pace], [s], load, t_bar)

    def quality(self, r: int, capturer: int) -> int:
        """Image quality index of robot ``r`` when ``capturer`` (-1: auto) co-controls the capture."""
        return self.c.qualities[r][1 if capturer < 0 else self.tier[capturer]]

    def speed(self, r: int, driver: int) -> float:
        return self.c.speeds[r][1 if driver < 0 else self.tier[driver]]

    def route(self, tasks: list[int]) -> list[int]:
        """The visiting order the scenario's route planner gives ``tasks``."""
        return self.route_planner(self.c.dist, tasks, self.c.base)

    def legs(self, route: list[int]) -> list[float]:
        """Lengths of the legs to each task of ``route`` from the base (the return leg excluded)."""
        here, out = self.c.base, []
        for t in route:
            out.append(self.c.dist[here][t])
            here = t
        return out

    def simulate(self, choice: Choice) -> tuple[Outcome, list[list[int]]]:
        """The kinematic simulation of ``choice`` with every record, and its routes (the scenario's own)."""
        return self.scenario.run(self.c, choice, fidelity="kinematic", record=True)

    def sectors(self, tasks: list[int], robots: list[int], offset: float = 0.0) -> dict[int, int]:
        """Split ``tasks`` into equal angular sectors around the base, one per robot."""
        d = self.xy[tasks] - self.base_xy
        angle = (np.arctan2(d[:, 1], d[:, 0]) + offset) % (2 * math.pi)
        order = np.argsort(angle, kind="stable")
        return {tasks[t]: robots[n * len(robots) // len(tasks)] for n, t in enumerate(order)}
