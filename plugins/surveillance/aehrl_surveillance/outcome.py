"""The exact outcome of a whole plan as network inputs (docs/model.md §6.7): the simulator's records, scaled.

Where the plan-state (``plan_state.py``) estimates what partial decisions imply and ignores waiting, an
outcome is what the event simulation of the whole plan gives, queueing included. Every time is a share of
the plan's own horizon ``H`` (its makespan), every count is a share of an even split (a human's jobs times the
humans over the POIs, as the plan-state's counts are), so the rows mean the same when the team, the POIs and the
mission grow 4x (setting (c)); the horizon itself enters once, in hours
over four (the fatigue clock's span), because fatigue runs on absolute time.

- task (j, 15): arrival, image ready, classification start and end, queueing wait (each / H), the wait
  squashed over ten minutes, success probability, expected points / 35, image quality one-hot (3: low,
  medium, upper_medium; high sets none), position
  in its robot's route (0 first, 1 last), scored before the deadline, slack to the deadline (/ deadline,
  clipped to [-1, 1]; 0 without one), H in hours / 4;
- human (k, 12): busy share in each quarter of [0, H] (4), idle time before its first job, its last job's
  end (each / H), that end in hours / 4 (its fatigue clock), jobs and classifications (x k / j), busy
  seconds / H, the mean success of its classifications (0.5 without one), its longest wait / H;
- robot (i, 4): tasks (x i / j), return time / H, first arrival / H, expected points it carries
  (x i / total points).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aehrl_core.domain.robots import QUALITIES
from aehrl_surveillance.robots import POINTS
from aehrl_surveillance.simulator import DETECT as CLASSIFY
from aehrl_surveillance.simulator import CompiledContext, Outcome

WINDOWS = 4  #: the quarters of the horizon in which a human's busy share is measured
HOUR = 3600.0
SQUASH_S = 600.0
POINTS_SCALE = float(max(POINTS.values()))
QUALITY_COLUMNS = len(QUALITIES) - 1  #: one-hot of low, medium, upper_medium; high is all zeros


class TaskColumns:
    """Where each quantity of the module's task row sits (times over the horizon H)."""

    ARRIVE, READY, START, END, WAIT, WAIT_SQUASHED, SUCCESS, POINTS, QUALITY = range(9)
    ROUTE_POSITION = QUALITY + QUALITY_COLUMNS  #: after the quality's one-hot
    ON_TIME, SLACK, HORIZON = range(ROUTE_POSITION + 1, ROUTE_POSITION + 4)
    DIM = HORIZON + 1


class HumanColumns:
    """Where each quantity of the module's human row sits."""

    BUSY = 0  #: the first of :data:`WINDOWS` busy shares
    IDLE_BEFORE, LAST_END, LAST_END_HOURS, JOBS, CLASSIFICATIONS, BUSY_SECONDS, MEAN_SUCCESS, LONGEST_WAIT = \
        range(BUSY + WINDOWS, BUSY + WINDOWS + 8)
    DIM = LONGEST_WAIT + 1


class RobotColumns:
    """Where each quantity of the module's robot row sits."""

    TASKS, RETURN, FIRST_ARRIVAL, POINTS_SHARE = range(4)
    DIM = POINTS_SHARE + 1


TASK_DIM, HUMAN_DIM, ROBOT_DIM = TaskColumns.DIM, HumanColumns.DIM, RobotColumns.DIM
DIMS = {"tasks": TASK_DIM, "humans": HUMAN_DIM, "robots": ROBOT_DIM}


def outcome_rows(compiled: CompiledContext, out: Outcome, routes: Sequence[Sequence[int]],
                 deadline_s: float | None) -> dict[str, np.ndarray]:
    """The rows of :mod:`this module <aehrl_surveillance.outcome>` from one recorded simulation."""
    T, Hu, R = TaskColumns, HumanColumns, RobotColumns
    j, k, i = len(compiled.difficulty), len(compiled.operator_tier), len(routes)
    horizon = max(out.makespan, 1.0)
    p = np.asarray(out.p)
    pts = np.asarray(compiled.points)
    ready, start, end = np.asarray(out.capture_end), np.asarray(out.start), np.asarray(out.end)
    wait = start - ready
    tasks = np.zeros((j, TASK_DIM))
    for column, times in ((T.ARRIVE, np.asarray(out.arrive)), (T.READY, ready), (T.START, start), (T.END, end)):
        tasks[:, column] = times / horizon
    tasks[:, T.WAIT] = wait / horizon
    tasks[:, T.WAIT_SQUASHED] = np.tanh(wait / SQUASH_S)
    tasks[:, T.SUCCESS] = p
    tasks[:, T.POINTS] = pts * (2.0 * p - 1.0) / POINTS_SCALE
    quality = np.asarray(out.quality)
    below = quality < QUALITY_COLUMNS  # the best quality sets none of the columns
    tasks[np.arange(j)[below], T.QUALITY + quality[below]] = 1.0
    for route in routes:
        for pos, t in enumerate(route):
            tasks[t, T.ROUTE_POSITION] = pos / max(1, len(route) - 1)
    if deadline_s is not None:
        tasks[:, T.ON_TIME] = end <= deadline_s
        tasks[:, T.SLACK] = np.clip((deadline_s - end) / deadline_s, -1.0, 1.0)
    else:
        tasks[:, T.ON_TIME] = 1.0
    tasks[:, T.HORIZON] = horizon / HOUR / 4.0
    humans = np.zeros((k, HUMAN_DIM))
    edges = np.linspace(0.0, horizon, WINDOWS + 1)
    for h, jobs in enumerate(out.busy):
        if not jobs:
            humans[h, Hu.IDLE_BEFORE], humans[h, Hu.MEAN_SUCCESS] = 1.0, 0.5
            continue
        s, e = np.array([b[0] for b in jobs]), np.array([b[1] for b in jobs])
        inside = np.minimum(e[None], edges[1:, None]) - np.maximum(s[None], edges[:-1, None])
        humans[h, Hu.BUSY:Hu.BUSY + WINDOWS] = inside.clip(min=0.0).sum(1) / (horizon / WINDOWS)
        humans[h, Hu.IDLE_BEFORE], humans[h, Hu.LAST_END] = s.min() / horizon, e.max() / horizon
        humans[h, Hu.LAST_END_HOURS] = e.max() / HOUR / 4.0
        classified = [b[3] for b in jobs if b[2] == CLASSIFY]
        humans[h, Hu.JOBS], humans[h, Hu.CLASSIFICATIONS] = len(jobs) * k / j, len(classified) * k / j
        humans[h, Hu.BUSY_SECONDS] = (e - s).sum() / horizon
        humans[h, Hu.MEAN_SUCCESS] = p[classified].mean() if classified else 0.5
        humans[h, Hu.LONGEST_WAIT] = wait[classified].max() / horizon if classified else 0.0
    robots = np.zeros((i, ROBOT_DIM))
    for r, route in enumerate(routes):
        robots[r, R.TASKS] = len(route) * i / j
        robots[r, R.RETURN] = out.robot_end[r] / horizon
        if route:
            robots[r, R.FIRST_ARRIVAL] = out.arrive[route[0]] / horizon
            robots[r, R.POINTS_SHARE] = float((pts[route] * (2.0 * p[route] - 1.0)).sum()) * i / compiled.total_points
    return {"tasks": tasks.astype(np.float32), "humans": humans.astype(np.float32),
            "robots": robots.astype(np.float32)}
