"""The mission simulator against docs/model.md §4: worked examples, hand computations, queues."""

import math

import pytest

import aehrl_core as ae
from aehrl_surveillance.human import complexity, fatigue, workload

from helpers import EXAMPLES


@pytest.mark.parametrize("stem", ["01-one-human-one-robot", "02-queue-for-one-operator", "03-setting-a-random-plan"])
def test_worked_examples_agree_to_1e9(stem, examples):
    want = examples[stem]
    got = ae.simulate(EXAMPLES / f"{stem}.context.json", EXAMPLES / f"{stem}.plan.json")
    assert got.expected == pytest.approx(want["expected"], abs=1e-9)
    assert got.makespan == pytest.approx(want["makespan"], abs=1e-9)
    for tid, rec in want["tasks"].items():
        mine = got.tasks[tid]
        assert mine.quality == rec["quality"]
        for key in ("arrive", "capture_end", "start", "end", "p"):
            assert getattr(mine, key) == pytest.approx(rec[key], abs=1e-9), (tid, key)


def ctx(humans, robots, tasks, base=(1000.0, 1000.0), area=(2000.0, 2000.0)):
    return {"area": list(area), "base": list(base),
            "humans": [{"id": f"H{n + 1}", "cognitive": c, "skill": s} for n, (c, s) in enumerate(humans)],
            "robots": [{"id": rid, "type": t} for rid, t in robots],
            "tasks": [{"id": f"T{n + 1}", "x": x, "y": y, "difficulty": d} for n, (x, y, d) in enumerate(tasks)]}


def plan(*rows, routes=None):
    out = {"assignments": [dict(zip(("task", "robot", "nav", "capture", "detect"), row)) for row in rows]}
    if routes:
        out["routes"] = routes
    return out


def test_one_human_one_robot_by_hand():
    # UAV co-driven by a high-skill human (22 m/s) over 500 m, captures alone (medium), same human classifies
    c = ctx([(0.5, 0.7)], [("R1", "uav")], [(300.0, 400.0, "medium")], base=(0.0, 0.0))
    r = ae.simulate(c, plan(("T1", "R1", "H1", "auto", "H1")))
    arrive = 500.0 / 22.0
    start = arrive + 10.0
    u = arrive / 300.0
    p = 0.5 + math.sin(0.5) * 1.0 * workload(u) * math.sin(0.7) * complexity(95.0)
    assert r.tasks["T1"].arrive == pytest.approx(arrive)
    assert r.tasks["T1"].quality == "medium"
    assert r.tasks["T1"].p == pytest.approx(p)
    assert r.expected == pytest.approx(25.0 * (2 * p - 1))
    assert r.makespan == pytest.approx(start + 95.0)  # the job ends after the UAV is home (33.3 s back)
    assert r.robots["R1"] == pytest.approx(start + 500.0 / 15.0)
    assert [(i.activity, i.start, i.end) for i in r.humans["H1"]] == [
        ("nav", 0.0, pytest.approx(arrive)), ("classify", pytest.approx(start), pytest.approx(start + 95.0))]


def test_human_co_controlling_two_robots_queues_them():
    # both robots ask H1 (low skill) to co-drive their first leg at t = 0: R1 first, R2 waits for the whole leg
    c = ctx([(0.3, 0.2)], [("R1", "ugv"), ("R2", "uav")], [(1500.0, 1000.0, "easy"), (1000.0, 400.0, "easy")])
    r = ae.simulate(c, plan(("T1", "R1", "H1", "auto", "onboard"), ("T2", "R2", "H1", "auto", "onboard")))
    assert r.tasks["T1"].arrive == pytest.approx(500.0 / 4.0)
    assert r.tasks["T2"].arrive == pytest.approx(500.0 / 4.0 + 600.0 / 10.0)
    assert r.tasks["T2"].p == 0.6  # UAV alone: medium quality, easy -> 0.6 onboard


def test_ties_go_to_the_robot_listed_first_not_the_lower_id():
    c = ctx([(0.3, 0.2)], [("R2", "ugv"), ("R1", "uav")], [(1500.0, 1000.0, "easy"), (1000.0, 400.0, "easy")])
    r = ae.simulate(c, plan(("T1", "R2", "H1", "auto", "onboard"), ("T2", "R1", "H1", "auto", "onboard")))
    assert r.tasks["T1"].arrive == pytest.approx(125.0)  # R2 is listed first, so it is served first
    assert r.tasks["T2"].arrive == pytest.approx(185.0)


def test_same_instant_job_before_next_leg_of_the_same_robot():
    # at T1's capture end the robot both sends H1 a classification and asks H1 to co-drive to T2:
    # the earlier task in the route wins, so the robot waits for the whole classification
    c = ctx([(0.5, 0.5)], [("R1", "uav")], [(1300.0, 1000.0, "hard"), (1300.0, 1400.0, "easy")])
    r = ae.simulate(c, plan(("T1", "R1", "auto", "auto", "H1"), ("T2", "R1", "H1", "auto", "onboard")))
    cap = 300.0 / 15.0 + 10.0
    assert r.tasks["T1"].start == pytest.approx(cap)
    t_bar = 195.0  # medium quality, hard
    assert r.tasks["T2"].arrive == pytest.approx(cap + t_bar + 400.0 / 15.0)  # medium tier co-drives at auto speed


def test_requests_of_an_instant_are_queued_before_anyone_picks():
    # R1 and R2 (UAVs, auto speed 15 m/s, 300 m each) both reach their POI at t = 20 s and both ask H1
    # to co-capture. R2's request is known from the start (auto leg); R1's only once H2 has served R1's
    # co-driving request at t = 0 (H2's skill 0.4 is the medium tier: auto speed). Served as they are
    # raised, R2 would go first; queued together at t = 20, the tie goes to R1, the lower robot index.
    c = ctx([(0.5, 0.7), (0.5, 0.4)], [("R1", "uav"), ("R2", "uav")],
            [(1300.0, 1000.0, "easy"), (1000.0, 1300.0, "easy")])
    r = ae.simulate(c, plan(("T1", "R1", "H2", "H1", "onboard"), ("T2", "R2", "auto", "H1", "onboard")))
    assert r.tasks["T1"].arrive == r.tasks["T2"].arrive == pytest.approx(20.0)
    assert r.tasks["T1"].capture_end == pytest.approx(30.0)  # R1 first: [20, 30]
    assert r.tasks["T2"].capture_end == pytest.approx(40.0)  # R2 waits for it: [30, 40]
    assert [(i.activity, i.robot, i.start, i.end) for i in r.humans["H1"]] == [
        ("capture", "R1", pytest.approx(20.0), pytest.approx(30.0)),
        ("capture", "R2", pytest.approx(30.0), pytest.approx(40.0))]


def test_fatigue_past_one_hour_of_work():
    # a far POI (big area), a low-skill human co-drives the UGV at 4 m/s for 3750 s, then classifies it
    c = ctx([(0.6, 0.2)], [("R1", "ugv")], [(15000.0, 0.0, "medium")], base=(0.0, 0.0), area=(20000.0, 20000.0))
    p_ = plan(("T1", "R1", "H1", "auto", "H1"))
    start = 15000.0 / 4.0 + 10.0
    u = 290.0 / 300.0
    rest = math.sin(0.6) * workload(u) * math.sin(0.2) * complexity(65.0)  # UGV alone: upper_medium, medium
    shift = ae.simulate(c, p_)
    assert shift.tasks["T1"].start == pytest.approx(start)
    assert shift.tasks["T1"].p == pytest.approx(0.5 + fatigue(start / 3600.0) * rest)
    assert fatigue(start / 3600.0) < 1.0
    busy_scenario = ae.load_scenario().replace(human_model={"type": "paper", "fatigue_clock": "busy"})
    busy = ae.simulate(c, p_, scenario=busy_scenario)
    assert busy.tasks["T1"].p == pytest.approx(0.5 + fatigue(3750.0 / 3600.0) * rest)


def test_deadline_scores_late_classifications_zero():
    c = ctx([(0.5, 0.7)], [("R1", "uav")], [(1300.0, 1000.0, "medium"), (700.0, 1000.0, "easy")])
    p_ = plan(("T1", "R1", "auto", "auto", "H1"), ("T2", "R1", "auto", "auto", "onboard"))
    free = ae.simulate(c, p_)
    sc = ae.load_scenario().replace(deadline_s=free.tasks["T1"].end - 1.0)
    late = ae.simulate(c, p_, scenario=sc)
    assert not late.tasks["T1"].scored and late.tasks["T2"].scored
    assert late.expected == pytest.approx(free.expected - 25.0 * (2 * free.tasks["T1"].p - 1))


def test_sampled_score_draws_once_per_task_in_context_order():
    import numpy as np

    # onboard detection of medium-quality images (UAV, auto): P = 0.6 easy, 0.4 medium, 0.2 hard (Table II);
    # the route visits the POIs in the reverse of the context order, so visit order and context order differ
    c = ctx([(0.5, 0.7)], [("R1", "uav")], [(1700.0, 1000.0, "easy"), (1300.0, 1000.0, "medium"),
                                            (1100.0, 1000.0, "hard")])
    rows = [(f"T{n}", "R1", "auto", "auto", "onboard") for n in (1, 2, 3)]
    p_, pts = (0.6, 0.4, 0.2), (15.0, 25.0, 35.0)

    def by_hand(draws):
        return sum(w if d < p else -w for d, p, w in zip(draws, p_, pts))

    differs = 0
    for seed in range(12):
        r = ae.simulate(c, plan(*rows), seed=seed)
        assert [r.tasks[f"T{n}"].arrive for n in (3, 2, 1)] == sorted(r.tasks[t].arrive for t in r.tasks)
        draws = np.random.default_rng(seed).random(3)
        assert r.sampled == by_hand(draws), seed  # draw n decides task n of the context
        differs += by_hand(draws[::-1]) != by_hand(draws)  # what drawing in visit order would give
    assert differs >= 3  # the seeds tell the two orders apart


def test_given_route_overrides_nearest_neighbour():
    c = ctx([(0.5, 0.7)], [("R1", "uav")], [(1300.0, 1000.0, "easy"), (1100.0, 1000.0, "easy")])
    rows = (("T1", "R1", "auto", "auto", "onboard"), ("T2", "R1", "auto", "auto", "onboard"))
    nn = ae.simulate(c, plan(*rows))
    assert nn.tasks["T2"].arrive < nn.tasks["T1"].arrive  # nearest first
    given = ae.simulate(c, plan(*rows, routes={"R1": ["T1", "T2"]}))
    assert given.tasks["T1"].arrive == pytest.approx(300.0 / 15.0)


def test_robot_without_tasks_stays_at_base_and_makespan_is_last_event():
    c = ctx([(0.5, 0.7)], [("R1", "uav"), ("R2", "ugv")], [(1300.0, 1000.0, "easy")])
    r = ae.simulate(c, plan(("T1", "R1", "auto", "auto", "onboard")))
    assert r.robots["R2"] == 0.0
    assert r.makespan == pytest.approx(2 * 300.0 / 15.0 + 10.0)


def test_fast_path_equals_full_simulation(setting_a):
    import numpy as np

    from aehrl_core.baselines.random import random_choice

    for n in range(5):
        context = setting_a.context("evaluation", 0, n)
        choice = random_choice(setting_a, context, np.random.default_rng(n))
        exp, mk = setting_a.expected(setting_a.compile(context), choice)
        full = ae.simulate(context, setting_a.plan_from_indices(context, choice), scenario=setting_a)
        assert exp == pytest.approx(full.expected, abs=1e-9) and mk == pytest.approx(full.makespan, abs=1e-9)
