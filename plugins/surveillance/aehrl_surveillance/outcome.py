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

TASK_DIM, HUMAN_DIM, ROBOT_DIM = 15, 12, 4
DIMS = {"tasks": TASK_DIM, "humans": HUMAN_DIM, "robots": ROBOT_DIM}
WINDOWS = 4  #: the quarters of the horizon in which a human's busy share is measured
HOUR = 3600.0
SQUASH_S = 600.0
POINTS_SCALE = float(max(POINTS.values()))
QUALITY_COLUMNS = len(QUALITIES) - 1  #: one-hot of low, medium, upper_medium; high is all zeros


def outcome_rows(compiled: CompiledContext, out: Outcome, routes: Sequence[Sequence[int]],
                 deadline_s: float | None) -> dict[str, np.ndarray]:
    """The rows of :mod:`this module <aehrl_surveillance.outcome>` from one recorded simulation."""
    j, k, i = len(compiled.difficulty), len(compiled.operator_tier), len(routes)
    horizon = max(out.makespan, 1.0)
    p = np.asarray(out.p)
    pts = np.asarray(compiled.points)
    ready, start, end = np.asarray(out.capture_end), np.asarray(out.start), np.asarray(out.end)
    wait = start - ready
    tasks = np.zeros((j, TASK_DIM))
    tasks[:, 0], tasks[:, 1], tasks[:, 2], tasks[:, 3] = np.asarray(out.arrive), ready, start, end
    tasks[:, :4] /= horizon
    tasks[:, 4] = wait / horizon
    tasks[:, 5] = np.tanh(wait / SQUASH_S)
    tasks[:, 6] = p
    tasks[:, 7] = pts * (2.0 * p - 1.0) / POINTS_SCALE
    quality = np.asarray(out.quality)
    below = quality < QUALITY_COLUMNS  # the best quality sets none of the columns
    tasks[np.arange(j)[below], 8 + quality[below]] = 1.0
    for route in routes:
        for pos, t in enumerate(route):
            tasks[t, 11] = pos / max(1, len(route) - 1)
    if deadline_s is not None:
        tasks[:, 12] = end <= deadline_s
        tasks[:, 13] = np.clip((deadline_s - end) / deadline_s, -1.0, 1.0)
    else:
        tasks[:, 12] = 1.0
    tasks[:, 14] = horizon / HOUR / 4.0
    humans = np.zeros((k, HUMAN_DIM))
    edges = np.linspace(0.0, horizon, WINDOWS + 1)
    for h, jobs in enumerate(out.busy):
        if not jobs:
            humans[h, 4], humans[h, 10] = 1.0, 0.5
            continue
        s, e = np.array([b[0] for b in jobs]), np.array([b[1] for b in jobs])
        inside = np.minimum(e[None], edges[1:, None]) - np.maximum(s[None], edges[:-1, None])
        humans[h, :WINDOWS] = inside.clip(min=0.0).sum(1) / (horizon / WINDOWS)
        humans[h, 4], humans[h, 5] = s.min() / horizon, e.max() / horizon
        humans[h, 6] = e.max() / HOUR / 4.0
        classified = [b[3] for b in jobs if b[2] == CLASSIFY]
        humans[h, 7], humans[h, 8] = len(jobs) * k / j, len(classified) * k / j
        humans[h, 9] = (e - s).sum() / horizon
        humans[h, 10] = p[classified].mean() if classified else 0.5
        humans[h, 11] = wait[classified].max() / horizon if classified else 0.0
    robots = np.zeros((i, ROBOT_DIM))
    for r, route in enumerate(routes):
        robots[r, 0] = len(route) * i / j
        robots[r, 1] = out.robot_end[r] / horizon
        if route:
            robots[r, 2] = out.arrive[route[0]] / horizon
            robots[r, 3] = float((pts[route] * (2.0 * p[route] - 1.0)).sum()) * i / compiled.total_points
    return {"tasks": tasks.astype(np.float32), "humans": humans.astype(np.float32),
            "robots": robots.astype(np.float32)}

