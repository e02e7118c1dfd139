"""Plan-state features of the surveillance scenario (docs/model.md §6.6): what upper decisions imply, in torch.

:func:`plan_inputs` turns contexts into the tensors the estimates need (positions in metres, speeds,
image tables, the operators' skill tiers); :func:`plan_state` reads them with the decisions known so far
(a subset of robot, nav, capture, detect as index tensors, the :class:`IndexedPlan` convention) and
returns per-entity features scaled to O(1) and every human job's estimated start and duration:

- a robot's tasks are visited in nearest-neighbour order from the base (the route planner's), at
  auto speed until ``nav`` is known, then at the co-driver's tier's speed; each stop takes the
  capture time; the image is ready when the capture ends;
- the image quality is the robot's auto quality until ``capture`` is known, then the capturing
  operator's tier's; ``t_bar`` and the onboard success follow from the image table;
- a human's utilisation at a job is its estimated busy seconds in the 300 s before the job starts,
  from the jobs known so far, and its fatigue factor that of the job's start on the shift clock.

Estimates ignore waiting for busy humans: they are features, never the score.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from aehrl_core.domain.context import Context, tier_of
from aehrl_core.domain.robots import QUALITIES, RobotType
from aehrl_core.models.plan_state import PlanState, window_overlap
from aehrl_surveillance.human import WINDOW_S
from aehrl_surveillance.robots import CAPTURE_S, DIFFICULTY_INDEX, P_RC, T_BAR
from aehrl_surveillance.fields import FIELDS

OFFSET = {f.name: f.offset for f in FIELDS}  #: a field's index of human 0 (the token takes 0)

HOUR = 3600.0
TASK_DIM = 12  #: robot known, route position, leg, arrival, image ready, nav known, co-driven, capture known,
#: quality, t_bar, onboard success, deadline slack
HUMAN_DIM = 6  #: committed hours, jobs, busy share, workload factor, fatigue factor, last job end
ROBOT_DIM = 3  #: tasks, route length, return time
DIMS = {"tasks": TASK_DIM, "humans": HUMAN_DIM, "robots": ROBOT_DIM}


def plan_inputs(contexts: Sequence[Context], robot_types: dict[str, RobotType]) -> dict[str, np.ndarray]:
    """Per context, what the estimates read (stacked over contexts of one team size)."""
    q = {name: n for n, name in enumerate(QUALITIES)}
    rows: dict[str, list] = {k: [] for k in ("xy", "base", "scale", "difficulty", "speed", "quality", "tier")}
    for c in contexts:
        types = [robot_types[r.type] for r in c.robots]
        rows["xy"].append([(t.x, t.y) for t in c.tasks])
        rows["base"].append(list(c.base))
        rows["scale"].append(max(c.area))
        rows["difficulty"].append([DIFFICULTY_INDEX[t.difficulty] for t in c.tasks])
        rows["speed"].append([(t.speed_low, t.speed_auto, t.speed_high) for t in types])
        rows["quality"].append([(q[t.quality_low], q[t.quality_auto], q[t.quality_high]) for t in types])
        rows["tier"].append([tier_of(h.skill) for h in c.humans])
    ints = {"difficulty", "quality", "tier"}
    return {k: np.asarray(v, dtype=np.int64 if k in ints else np.float32) for k, v in rows.items()}


def nearest_neighbour_routes(xy: torch.Tensor, base: torch.Tensor, robot: torch.Tensor, n_robots: int
                             ) -> tuple[torch.Tensor, torch.Tensor]:
    """Each task's position in its robot's route and the distance of the leg to it.

    Shapes: xy (B, j, 2), base (B, 2), robot (B, j) long -> (position (B, j) long, leg (B, j)).
    """
    b, j, _ = xy.shape
    points = torch.cat([xy, base.unsqueeze(1)], dim=1)  # (B, j + 1, 2), the base last
    dist = torch.cdist(points, points)  # (B, j + 1, j + 1)
    left = torch.nn.functional.one_hot(robot, n_robots).transpose(1, 2).bool()  # (B, i, j)
    left = torch.cat([left, left.new_zeros(b, n_robots, 1)], dim=2)  # the base is never left to visit
    here = torch.full((b, n_robots), j, dtype=torch.long, device=xy.device)
    position = xy.new_zeros(b, j + 1)  # column j collects the robots that have nothing left
    leg = xy.new_zeros(b, j + 1)
    for step in range(int(left.sum(-1).max())):
        d = dist.gather(1, here.unsqueeze(-1).expand(b, n_robots, j + 1)).masked_fill(~left, float("inf"))
        best_d, best = d.min(-1)  # (B, i); ties go to the task listed first
        live = torch.isfinite(best_d)
        best = torch.where(live, best, torch.full_like(best, j))
        position.scatter_(1, best, torch.full_like(best_d, float(step)))
        leg.scatter_(1, best, torch.where(live, best_d, torch.zeros_like(best_d)))
        left.scatter_(2, best.unsqueeze(-1), False)
        here = torch.where(live, best, here)
    return position[:, :j].long(), leg[:, :j]


def fatigue(hours: torch.Tensor) -> torch.Tensor:
    """E_f of :mod:`aehrl_surveillance.human`, elementwise."""
    return torch.where(hours < 1.0, torch.ones_like(hours), (-0.3 * hours + 1.3).clamp(min=0.1))


def workload(u: torch.Tensor) -> torch.Tensor:
    """E_w of :mod:`aehrl_surveillance.human`, elementwise."""
    low = -2.47 * u * u + 2.22 * u + 0.5
    high = -4.08 * u * u + 5.31 * u - 0.724
    return torch.where(u < 0.45, low, torch.where(u < 0.65, torch.ones_like(u), high))


def plan_state(inputs: dict[str, torch.Tensor], decisions: dict[str, torch.Tensor],
               deadline_s: float | None = None, previous: PlanState | None = None) -> PlanState:
    """The features of the decisions known so far. Shapes: inputs of :func:`plan_inputs` as tensors,
    decisions[field] (B, j) long -> PlanState(tasks (B, j, 12), humans (B, k, 6), robots (B, i, 3), jobs).
    ``previous``, the plan-state of fewer decisions of the same plans, lends its routes."""
    xy, base, scale = inputs["xy"], inputs["base"], inputs["scale"]
    b, j, _ = xy.shape
    speed, quality, tier = inputs["speed"], inputs["quality"], inputs["tier"]
    n_robots, k = speed.shape[1], tier.shape[1]
    diff = inputs["difficulty"]
    dtype, device = xy.dtype, xy.device
    zeros = xy.new_zeros(b, j)
    unit = scale.view(b, 1)
    t_bar_table = torch.tensor(T_BAR, dtype=dtype, device=device)
    p_rc_table = torch.tensor(P_RC, dtype=dtype, device=device)

    def human_of(field: str) -> torch.Tensor | None:  # (B, j) human index, -1 for the token
        return decisions[field] - OFFSET[field] if field in decisions else None

    nav, capture, detect = human_of("nav"), human_of("capture"), human_of("detect")
    robot = decisions.get("robot")
    tasks = xy.new_zeros(b, j, TASK_DIM)
    robots = xy.new_zeros(b, n_robots, ROBOT_DIM)
    jobs: dict[str, tuple[torch.Tensor, torch.Tensor]] = {}
    if robot is None:  # no route yet: the straight leg from the base at the team's mean auto speed
        leg = (xy - base.unsqueeze(1)).norm(dim=-1)
        leg_s = leg / speed[:, :, 1].mean(1, keepdim=True)
        arrive = leg_s
        q = quality[:, :, 1].to(dtype).mean(1, keepdim=True).round().long().expand(b, j)  # the team's usual
    else:
        cached = previous.private.get("routes") if previous is not None else None
        if cached is not None and cached[0] is robot:
            position, leg = cached[1], cached[2]
        else:
            position, leg = nearest_neighbour_routes(xy, base, robot, n_robots)
        tier_of_nav = tier.gather(1, nav.clamp(min=0)) if nav is not None else None
        mode = torch.where(nav >= 0, tier_of_nav, torch.ones_like(nav)) if nav is not None else torch.ones_like(robot)
        robot_speed = speed.gather(1, robot.unsqueeze(-1).expand(b, j, 3))  # (B, j, 3)
        leg_s = leg / robot_speed.gather(2, mode.unsqueeze(-1)).squeeze(-1)
        # arrival: the legs and captures before this stop on the same route
        same = robot.unsqueeze(2) == robot.unsqueeze(1)  # (B, j, j): [t, u] same robot
        before = same & (position.unsqueeze(1) <= position.unsqueeze(2))  # u visited no later than t
        arrive = (before.to(dtype) * (leg_s + CAPTURE_S).unsqueeze(1)).sum(-1) - CAPTURE_S
        q_auto = quality.gather(1, robot.unsqueeze(-1).expand(b, j, 3))  # (B, j, 3)
        if capture is not None:
            cap_mode = torch.where(capture >= 0, tier.gather(1, capture.clamp(min=0)), torch.ones_like(capture))
            q = q_auto.gather(2, cap_mode.unsqueeze(-1)).squeeze(-1)
        else:
            q = q_auto[:, :, 1]
        last = torch.zeros(b, n_robots, dtype=dtype, device=device).scatter_reduce(
            1, robot, arrive + CAPTURE_S, reduce="amax", include_self=True)
        last_stop = torch.full((b, n_robots), -1, dtype=torch.long, device=device).scatter_reduce(
            1, robot, position, reduce="amax", include_self=True)
        is_last = position == last_stop.gather(1, robot)
        back = torch.zeros(b, n_robots, dtype=dtype, device=device).scatter_add(
            1, robot, torch.where(is_last, (xy - base.unsqueeze(1)).norm(dim=-1), zeros))
        length = torch.zeros(b, n_robots, dtype=dtype, device=device).scatter_add(1, robot, leg) + back
        count = torch.zeros(b, n_robots, dtype=dtype, device=device).scatter_add(1, robot, torch.ones_like(leg))
        robots[..., 0] = count * (n_robots / j)
        robots[..., 1] = length / unit
        robots[..., 2] = (last + back / speed[:, :, 1]) / HOUR
        tasks[..., 0] = 1.0
        tasks[..., 1] = position.to(dtype) / count.gather(1, robot).clamp(min=1.0)
    ready = arrive + CAPTURE_S
    t_bar = t_bar_table[q, diff]
    tasks[..., 2] = leg / unit
    tasks[..., 3] = arrive / HOUR
    tasks[..., 4] = ready / HOUR
    if nav is not None:
        tasks[..., 5] = 1.0
        tasks[..., 6] = (nav >= 0).to(dtype)
    if capture is not None:
        tasks[..., 7] = 1.0
    tasks[..., 8] = q.to(dtype) / (len(QUALITIES) - 1)
    tasks[..., 9] = t_bar / 100.0
    tasks[..., 10] = p_rc_table[q, diff]
    if deadline_s is not None:
        tasks[..., 11] = (deadline_s - ready - t_bar) / HOUR
    # the job each human field would create at each task: (start, seconds)
    jobs = {"nav": (arrive - leg_s, leg_s), "capture": (arrive, torch.full_like(arrive, CAPTURE_S)),
            "detect": (ready, t_bar)}
    named = {f: (jobs[f], decisions[f] - OFFSET[f]) for f in jobs if f in decisions}
    private = {"routes": (robot, position, leg)} if robot is not None else {}
    return PlanState(tasks=tasks, humans=_humans(named, k, j, xy), robots=robots, jobs=jobs, ready=ready,
                     window_s=WINDOW_S, deadline_s=deadline_s, private=private)


def _humans(named: dict[str, tuple[tuple[torch.Tensor, torch.Tensor], torch.Tensor]], k: int, j: int,
            like: torch.Tensor) -> torch.Tensor:
    """Per human: the hours, count, busy share, workload and fatigue of the jobs named so far.
    Shapes: named[field] = ((start, seconds) (B, j), human (B, j), -1 for none) -> (B, k, 6)."""
    if not named:
        return like.new_zeros(like.shape[0], k, HUMAN_DIM)
    start = torch.cat([s for (s, _), _ in named.values()], 1)  # (B, m)
    duration = torch.cat([d for (_, d), _ in named.values()], 1)
    owner = torch.cat([h for _, h in named.values()], 1)
    end = start + duration
    mine = torch.nn.functional.one_hot(owner.clamp(min=0), k).to(start.dtype) * (owner >= 0).unsqueeze(-1).to(
        start.dtype)  # (B, m, k)
    same = mine @ mine.transpose(1, 2)  # (B, m, m): both jobs of one human
    u = ((window_overlap(start, duration, WINDOW_S) * same).sum(-1) / WINDOW_S).clamp(max=1.0)  # busy share
    count = mine.sum(1)  # (B, k)
    per = count.clamp(min=1.0)
    out = start.new_zeros(start.shape[0], k, HUMAN_DIM)
    out[..., 0] = (mine * duration.unsqueeze(-1)).sum(1) / HOUR
    out[..., 1] = count * (k / max(1, j))
    out[..., 2] = (mine * u.unsqueeze(-1)).sum(1) / per
    out[..., 3] = (mine * workload(u).unsqueeze(-1)).sum(1) / per
    out[..., 4] = (mine * fatigue(start / HOUR).unsqueeze(-1)).sum(1) / per
    out[..., 5] = (mine * end.unsqueeze(-1)).amax(1) / HOUR
    return out
