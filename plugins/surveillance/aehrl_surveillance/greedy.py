"""The surveillance scenario's constructive greedy, and the structured plans local search starts from.

Both read the scenario's own model -- robot tables, image tables and the human model's success
function -- off the compiled context, and return a :class:`Plan` with default routes.

What good plans look like (docs/model.md §4.4 Human model): the score has no time term, so the best plans
send classifications to the strongest human(s), get high-quality images (a UGV whose capture a
high-tier operator co-controls), and pace each classifier into the ideal workload band by slowing
the robots that feed it (low-tier operators co-driving), while fatigue bounds how long that can
last. :func:`greedy` builds such a plan from a load model; :func:`local_search` starts from the
best of several such structured plans and anneals over small changes, counted in simulations.

With a deadline (``deadline_s``: a classification ending later scores 0) pacing and one long robot
stream stop paying: the greedy then loads no human past what she can finish by the deadline at her
pace, paces no robot past it, and moves the POIs its plan still finishes late to the robot and
classifier that finish them in time (:func:`meet_deadline`). Without one, its plans are the paper
objective's, unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_surveillance.fields import CAPTURE, DETECT, NAV
from aehrl_surveillance.robots import CAPTURE_S, P_RC, T_BAR
from aehrl_surveillance.simulator import Outcome, expected_score
from aehrl_surveillance.team import FIELDS, HO, LO, Choice, Team

#: workload the greedy paces each classifier to (the ideal band is [0.45, 0.65)); one plan each
PACES = (0.5, 0.6, 0.7)


def _capturer(team: Team) -> int:
    """The high-tier operator with the least classification strength, else -1 (auto)."""
    for h in team.by_strength[::-1]:
        if team.tier[h] == HO:
            return int(h)
    return -1


def _detections(team: Team, quality: int, pace: float, capturer: int) -> np.ndarray:
    """Detect per task (-1 onboard): hardest first, each to the best option given the loads so far."""
    key = (quality, pace, capturer)
    if key not in team.memo:
        team.memo[key] = _assign_detections(team, quality, pace, capturer)
    return team.memo[key].copy()


def _assign_detections(team: Team, quality: int, pace: float, capturer: int) -> np.ndarray:
    load = np.zeros(team.k)
    detect = np.full(team.j, -1)
    for t in np.argsort(-team.points, kind="stable"):
        d, pts = team.diff[t], team.points[t]
        t_bar = T_BAR[quality][d]
        best, best_v = -1, pts * (2 * P_RC[quality][d] - 1)
        for h in range(team.k):
            extra = CAPTURE_S if h == capturer else 0.0
            if team.deadline is not None and (load[h] + extra + t_bar) / pace > team.deadline:
                continue  # at this pace she would finish it after the deadline
            start = (load[h] + extra) / pace
            v = pts * (2 * team.p_human(h, t_bar, start, load[h] + extra, pace) - 1)
            if v > best_v + 1e-9:
                best, best_v = h, v
        if best >= 0:
            load[best] += t_bar + (CAPTURE_S if best == capturer else 0.0)
        detect[t] = best
    return detect


def _tour(team: Team, r: int, tasks: list[int], driver: int = -1) -> tuple[list[int], float, float]:
    """Robot ``r``'s route over ``tasks``, its driving length, and its seconds with ``driver`` (captures in)."""
    route = team.route(tasks)
    length = sum(team.legs(route))
    return route, length, length / team.speed(r, driver) + CAPTURE_S * len(route)


def _pace_legs(team: Team, r: int, tasks: list[int], target: float, driver: int, nav: np.ndarray) -> None:
    """Let ``driver`` co-drive a share of robot ``r``'s legs so that its tour lasts about ``target`` s."""
    if not tasks or driver < 0:
        return
    route, _, alone = _tour(team, r, tasks)
    _, _, driven = _tour(team, r, tasks, driver)
    if abs(driven - alone) < 1e-9 or (target - alone) * (driven - alone) <= 0:
        return  # this driver moves the tour away from the target
    share = min(1.0, (target - alone) / (driven - alone))
    for n, t in enumerate(route):
        if math.floor((n + 1) * share) > math.floor(n * share):
            nav[t] = driver + NAV.offset


def greedy_choice(team: Team, pace: float, *, shared: bool = False, capture_by_classifier: bool = False,
                  offset: float = 0.0) -> Choice:
    """One constructive plan: detections by load, robots by sectors, legs paced by co-driving.

    ``shared``: all tasks on as few best-image robots as keep up with the busiest classifier (its
    work / ``pace``); otherwise one robot stream per classifier and onboard tasks on the rest.
    ``capture_by_classifier``: a high-tier classifier co-controls its own captures.
    """
    j = team.j
    capturer = _capturer(team)
    robots = sorted(range(team.i), key=lambda r: (-team.quality(r, capturer), -team.c.speeds[r][1], r))
    quality = team.quality(robots[0], capturer)
    best_robots = [r for r in robots if team.quality(r, capturer) == quality]
    detect = _detections(team, quality, pace, -1 if capture_by_classifier else capturer)
    classifiers = [int(h) for h in team.by_strength if (detect == h).any()]
    capture = np.full(j, capturer)
    if capture_by_classifier:
        own = np.array([h >= 0 and team.tier[h] == HO for h in detect], dtype=bool)
        capture[own] = detect[own]
    t_bar = np.array([T_BAR[quality][d] for d in team.diff])
    work = {h: float(t_bar[detect == h].sum() + CAPTURE_S * ((capture == h) & (detect == h)).sum())
            for h in classifiers}
    robot = np.zeros(j, dtype=np.int64)
    tasks = list(range(j))
    if shared or not classifiers:
        duration = max(work.values(), default=0.0) / pace
        if team.deadline is not None:
            duration = min(duration, team.deadline)  # no robot paced, nor loaded, past the deadline
        for m in range(1, len(best_robots) + 1):
            groups = team.sectors(tasks, best_robots[:m], offset)
            robot[list(groups)] = list(groups.values())
            if max(_tour(team, r, [t for t in tasks if robot[t] == r])[2] for r in best_robots[:m]) <= duration:
                break
        targets = {r: duration for r in best_robots}
    else:
        targets = {}
        for n, h in enumerate(classifiers):
            r = robots[n % len(robots)]
            robot[detect == h] = r
            targets[r] = targets.get(r, 0.0) + work[h] / pace
        onboard = [t for t in tasks if detect[t] < 0]
        if onboard:
            spare = [r for r in best_robots if r not in targets] or best_robots
            for t, r in team.sectors(onboard, spare, offset).items():
                robot[t] = r
    # co-drivers: low-tier humans who classify nothing, weakest first, one per robot while they last
    drivers = [int(h) for h in team.by_strength[::-1] if team.tier[h] == LO and int(h) not in classifiers]
    nav = np.zeros(j, dtype=np.int64)
    for n, (r, target) in enumerate(targets.items()):
        driver = drivers[n % len(drivers)] if drivers else -1
        if team.deadline is not None:
            target = min(target, team.deadline)
        _pace_legs(team, r, [t for t in tasks if robot[t] == r], target, driver, nav)
    choice = {"robot": robot, "nav": nav, "capture": capture + CAPTURE.offset, "detect": detect + DETECT.offset}
    return choice if team.deadline is None else meet_deadline(team, choice)


def _free_at(busy: list[tuple[float, float, int, int]], t: float, task: int) -> float:
    """When a human with these busy intervals (in time order) is first idle from ``t`` on, ``task``'s own left out."""
    for s, e, _, other in busy:
        if other != task and s <= t < e:
            t = e
    return t


def _options(team: Team, out: Outcome, routes: list[list[int]], choice: Choice, t: int) -> Iterator[tuple]:
    """``(expected points, end, robot, detect)`` of POI ``t`` on each robot with each classifier (-1: onboard).

    On its own robot it keeps its capture end and quality; on another it is appended to that robot's
    route, flown at auto speed from its last capture and captured automatically. A human takes it
    when she is first idle after the capture (her queue as simulated), with her success at that time.
    """
    c, d, pts = team.c, team.diff[t], team.points[t]
    for r in range(team.i):
        if r == choice["robot"][t]:
            captured, q = out.capture_end[t], out.quality[t]
        else:
            last = routes[r][-1] if routes[r] else c.base
            left = out.capture_end[last] if routes[r] else 0.0
            captured, q = left + c.dist[last][t] / c.speeds[r][1] + CAPTURE_S, c.qualities[r][1]
        yield pts * (2 * P_RC[q][d] - 1), captured, r, -1
        for h in range(team.k):
            start = _free_at(out.busy[h], captured, t)
            before = [(s, e) for s, e, _, other in out.busy[h] if e <= start and other != t]
            p = c.success(h, start, [s for s, _ in before], [e for _, e in before], sum(e - s for s, e in before),
                          T_BAR[q][d])
            yield pts * (2 * p - 1), start + T_BAR[q][d], r, h


def meet_deadline(team: Team, choice: Choice) -> Choice:
    """``choice`` with the POIs it finishes after the deadline moved to where they finish in time.

    Each round simulates the plan (the scenario's kinematics: legs, 10 s captures, ``t_bar``, every
    human's FIFO queue) and takes the most valuable late POI not moved yet to the robot and classifier
    (onboard or a human, see :func:`_options`) worth the most among those that finish it by the
    deadline, the earliest on a tie, with no co-driver and its capture automatic off its own robot.
    A POI nothing finishes in time with positive points is skipped: onboard on its robot, nobody
    co-piloting it, so it scores 0 and holds no human up. Returns the best plan of the rounds by the
    simulated score (never worse than ``choice``).
    """
    deadline = team.deadline
    assert deadline is not None
    cur = {f: np.array(choice[f]) for f in FIELDS}
    best, best_choice = -math.inf, choice
    moved: set[int] = set()
    for _ in range(team.j + 1):
        out, routes = team.simulate(cur)
        score = expected_score(team.c, out.p, out.end, deadline)
        if score > best + 1e-9:
            best, best_choice = score, {f: a.copy() for f, a in cur.items()}
        late = [t for t in range(team.j) if out.end[t] > deadline and t not in moved]
        if not late:
            break
        t = max(late, key=lambda n: (team.points[n], out.end[n]))
        moved.add(t)
        fits = [o for o in _options(team, out, routes, cur, t) if o[1] <= deadline and o[0] > 0]
        value, _, r, h = max(fits, key=lambda o: (o[0], -o[1]), default=(0.0, 0.0, cur["robot"][t], -1))
        if r != cur["robot"][t] or not fits:
            cur["capture"][t] = CAPTURE.offset - 1  # the auto token
        cur["robot"][t], cur["nav"][t], cur["detect"][t] = r, NAV.offset - 1, h + DETECT.offset
    return best_choice


def greedy(scenario, context: Context, *, seed: int = 0, budget: int | None = None) -> Plan:
    """The best of the constructive variants of :func:`greedy_choices`, by the scenario's own simulation.

    Each variant assigns detections hardest task first to the option (onboard or a human) with the
    highest expected points given the loads so far (fatigue from the load at the pacing target),
    gives robots spatial sectors, and co-drives legs slow to pace the classifiers. ``seed``
    rotates the sectors; ``budget`` is unused (it simulates ``4 * len(PACES)`` plans; with a deadline each
    variant's :func:`meet_deadline` simulates up to one more per POI).
    """
    del budget
    compiled = scenario.compile(context)
    team = Team(compiled, scenario)
    offset = float(np.random.default_rng(seed).uniform(0, 2 * math.pi)) if seed else 0.0
    best = max(greedy_choices(team, offset), key=lambda ch: scenario.expected(compiled, ch).score)
    return scenario.plan_from_indices(context, best)


def greedy_choices(team: Team, offset: float = 0.0) -> Iterator[Choice]:
    """The greedy's variants: shared or per-classifier robots, who captures, each pacing target."""
    for shared in (True, False):
        for by_classifier in (False, True):
            for pace in PACES:
                yield greedy_choice(team, pace, shared=shared, capture_by_classifier=by_classifier, offset=offset)


# -- structured starts ------------------------------------------------------------------------


def pattern_choice(team: Team, robots: int, capture: str, nav: str, classifiers: int) -> Choice | None:
    """One expert classifies (a second takes every third task), ``robots`` robots in sectors drive.

    ``capture``: ``expert``, ``operator`` (see :func:`_capturer`) or ``auto``; ``nav``: ``slow`` (each
    robot co-driven by a low-tier non-classifier), ``one`` (every leg by the weakest non-classifier,
    which serialises the robots) or ``auto``. ``None`` where the team cannot staff the pattern.
    """
    j = team.j
    if team.k == 0:
        return None
    expert = int(team.by_strength[0])
    second = int(team.by_strength[1]) if team.k > 1 else expert
    capturer = {"expert": expert, "operator": _capturer(team), "auto": -1}[capture]
    if capture == "operator" and capturer < 0:
        return None
    fleet = sorted(range(team.i), key=lambda r: (-team.quality(r, capturer), -team.c.speeds[r][1], r))[:robots]
    if len(fleet) < robots:
        return None
    choice = {"robot": np.zeros(j, dtype=np.int64), "nav": np.zeros(j, dtype=np.int64),
              "capture": np.full(j, capturer + CAPTURE.offset, dtype=np.int64),
              "detect": np.full(j, expert + DETECT.offset)}
    if classifiers == 2:
        choice["detect"][np.arange(j) % 3 == 2] = second + DETECT.offset
    for t, r in team.sectors(list(range(j)), fleet).items():
        choice["robot"][t] = r
    busy = {expert, second} if classifiers == 2 else {expert}
    others = [int(h) for h in team.by_strength[::-1] if int(h) not in busy]
    if nav == "slow":
        drivers = [h for h in others if team.tier[h] == LO]
        if not drivers:
            return None
        for n, r in enumerate(fleet):
            choice["nav"][choice["robot"] == r] = drivers[n % len(drivers)] + NAV.offset
    elif nav == "one":
        if not others:
            return None
        choice["nav"][:] = others[0] + NAV.offset
    return choice


#: (robots, capture, nav, classifiers), most often best first (measured on setting a)
PATTERNS = [(1, "expert", "slow", 1), (1, "operator", "slow", 1), (1, "expert", "slow", 2),
            (1, "operator", "auto", 2), (1, "expert", "auto", 1), (1, "operator", "slow", 2),
            (1, "expert", "one", 1), (2, "operator", "slow", 1), (1, "operator", "auto", 1),
            (2, "expert", "slow", 1), (3, "operator", "slow", 2), (1, "auto", "slow", 1),
            (2, "operator", "slow", 2), (1, "expert", "auto", 2), (3, "operator", "slow", 1),
            (2, "operator", "auto", 1)]


def starts(team: Team, offset: float = 0.0) -> Iterator[Choice]:
    """Structured plans, the most promising first: the greedy's, then expert-centred patterns."""
    yield from greedy_choices(team, offset)
    for pattern in PATTERNS:
        choice = pattern_choice(team, *pattern)
        if choice is not None:
            yield choice
