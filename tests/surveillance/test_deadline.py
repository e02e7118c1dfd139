"""Missions with a time limit (docs/model.md §4.6): the 30-minute settings, and a greedy that knows the deadline.

Without a deadline the greedy's plans are pinned to the ones it made before it knew deadlines (the
paper's objective is unchanged); with one it splits a robot's POIs when one robot cannot finish them.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.domain.context import Context
from aehrl_surveillance.greedy import _detections, greedy, greedy_choices
from aehrl_surveillance.local_search import local_search
from aehrl_surveillance.team import FIELDS, Team


@pytest.mark.parametrize("letter", ["a", "b", "c"])
def test_the_30_minute_settings_are_the_papers_with_a_deadline(letter):
    paper, timed = ae.load_scenario(f"setting_{letter}"), ae.load_scenario(f"setting_{letter}_30min")
    assert timed.name == f"setting_{letter}_30min" and timed.config.deadline_s == 1800
    assert paper.config.deadline_s is None
    same = {"name", "description", "deadline_s"}
    assert timed.config.model_dump(exclude=same) == paper.config.model_dump(exclude=same)
    assert timed.context("evaluation", 0, 3) == paper.context("evaluation", 0, 3)  # the same missions


# -- no deadline: today's plans ---------------------------------------------------------------

#: greedy plans on setting (a)'s evaluation contexts ``(index, seed)``, made before the greedy knew
#: deadlines: one digit per task and field (index arrays, the IndexedPlan convention)
PINNED = {
    (0, 0): ("0" * 50, "0" * 50, "3" * 50, "3" * 50),
    (1, 0): ("0" * 50, "2" * 50, "4" * 50, "00330030303003003033033333030000333333033333330300"),
    (2, 0): ("1" * 50, "5" * 50, "2" * 50, "2" * 50),
    (3, 5): ("0" * 50, "4" * 50, "2" * 50, "22222202202222022022022202022020222202202022002222"),
}
#: local_search(seed=1, budget=100) on context 4, whose starts are the greedy's
PINNED_SEARCH = ("22222222222222242222222222222222222222222222222222",
                 "02552525555555555555551255555555555552552552115221",
                 "33333333313333333431333133043331333213133333333333",
                 "44440404000040440444444444444044440443000044044404")
#: sha256 of every greedy variant (greedy_choices, offset 0.7) on the first evaluation contexts
VARIANTS = {("setting_a", 5): "c38417a47296ccb7fe30fc00d4f6b7d3a9aa9e90d48415cf81b898b082ce22d3",
            ("setting_b", 2): "61b729c4159e2cb7dea9ff8d93f4446987e4e7faa334a94d7fbe2385f4ef6219"}


def digits(scenario, context, plan) -> tuple[str, ...]:
    choice = scenario.check(plan, context).choice
    return tuple("".join(str(int(v)) for v in choice[f]) for f in FIELDS)


@pytest.mark.parametrize("index, seed", sorted(PINNED))
def test_without_a_deadline_the_greedy_plans_as_before(setting_a, index, seed):
    context = setting_a.context("evaluation", 0, index)
    assert digits(setting_a, context, greedy(setting_a, context, seed=seed)) == PINNED[index, seed]


def test_without_a_deadline_local_search_plans_as_before(setting_a):
    context = setting_a.context("evaluation", 0, 4)
    assert digits(setting_a, context, local_search(setting_a, context, seed=1, budget=100)) == PINNED_SEARCH


@pytest.mark.parametrize("setting, count", sorted(VARIANTS))
def test_without_a_deadline_every_greedy_variant_is_as_before(setting, count):
    scenario = ae.load_scenario(setting)
    digest = hashlib.sha256()
    for index in range(count):
        context = scenario.context("evaluation", 0, index)
        for choice in greedy_choices(Team(scenario.compile(context), scenario), 0.7):
            for f in FIELDS:
                digest.update(np.asarray(choice[f]).astype("<i8").tobytes())
    assert digest.hexdigest() == VARIANTS[setting, count]


# -- a deadline: by hand ----------------------------------------------------------------------

#: One human (medium-tier skill, so nobody co-captures), a UGV and a UAV at the base (100, 100), two
#: easy POIs 60 m east (T1) and west (T2) of it, a 40 s deadline. Auto speeds 6 m/s (UGV), 15 m/s
#: (UAV); captures 10 s; auto image quality upper_medium (UGV: P_rc 0.7 on easy, t_bar 25 s) and
#: medium (UAV: P_rc 0.6, t_bar 35 s).
TWO_POIS = {"area": [200, 200], "base": [100, 100],
            "humans": [{"id": "H1", "cognitive": 0.78, "skill": 0.5}],
            "robots": [{"id": "UGV", "type": "ugv"}, {"id": "UAV", "type": "uav"}],
            "tasks": [{"id": "T1", "x": 160, "y": 100, "difficulty": "easy"},
                      {"id": "T2", "x": 40, "y": 100, "difficulty": "easy"}]}
DEADLINE = 40.0


def test_a_deadline_that_one_robot_misses_gets_the_pois_split(setting_a):
    context = Context.model_validate(TWO_POIS)
    timed = setting_a.replace(deadline_s=DEADLINE)
    # without the deadline the greedy loads the best-image robot (the UGV) with both, for H1 to classify
    paper_plan = greedy(setting_a, context)
    assert {a.robot for a in paper_plan.assignments} == {"UGV"} and {a.detect for a in paper_plan.assignments} == {"H1"}
    # that plan under the deadline: T1 captured at 60/6 + 10 = 20 s, H1 classifies 20..45 s > 40 s: 0;
    # T2 reached at 20 + 120/6 = 40 s, captured at 50 s > 40 s: 0 -- one robot misses the deadline
    assert timed.simulate(context, paper_plan).expected == 0.0
    plan = greedy(timed, context)
    by_task = {a.task: a for a in plan.assignments}
    # the deadline-aware greedy: T2 flown by the UAV (60/15 + 10 = 14 s), both classified onboard (H1
    # would end T1 at 20 + 25 = 45 s, T2 at 14 + 35 = 49 s: too late); nobody co-drives or co-captures
    assert (by_task["T1"].robot, by_task["T2"].robot) == ("UGV", "UAV")
    assert all((a.nav, a.capture, a.detect) == ("auto", "auto", "onboard") for a in plan.assignments)
    result = timed.simulate(context, plan)
    assert (result.tasks["T1"].end, result.tasks["T2"].end) == pytest.approx((20.0, 14.0))
    # points (2 P_rc - 1): T1 15 (2 * 0.7 - 1) = 6, T2 15 (2 * 0.6 - 1) = 3; 9 in all (both before 40 s)
    assert result.expected == pytest.approx(15 * (2 * 0.7 - 1) + 15 * (2 * 0.6 - 1)) == pytest.approx(9.0)
    # the best of what one robot can do is worse: the UGV onboard gets T1 (6) in time, never T2
    one_robot = ae.load_plan({"assignments": [{"task": t, "robot": "UGV", "nav": "auto", "capture": "auto",
                                               "detect": "onboard"} for t in ("T1", "T2")]}, context,
                             scenario=timed)[0]
    assert timed.simulate(context, one_robot).expected == pytest.approx(6.0)


def test_local_search_starts_from_the_deadline_aware_greedy(setting_a):
    context = Context.model_validate(TWO_POIS)
    timed = setting_a.replace(deadline_s=DEADLINE)
    # one simulation scores the first start (the greedy's first variant) and nothing is left to anneal
    assert timed.simulate(context, local_search(timed, context, budget=1)).expected == pytest.approx(9.0)


@pytest.mark.parametrize("deadline, detect", [(None, [0, 0]), (100.0, [0, 0]), (60.0, [0, -1]), (40.0, [-1, -1])])
def test_the_greedy_gives_a_human_no_job_she_would_end_past_the_deadline(setting_a, deadline, detect):
    # TWO_POIS on the UGV (upper_medium: t_bar 25 s on easy), paced at 0.5: H1's n-th job ends at
    # about 25 n / 0.5 = 50 n s. Her P (0.836: 0.5 + sin 0.78 sin 0.5 F_s(25), workload and fatigue 1 at
    # the pace) beats onboard's 0.7, so without a deadline she takes both. By 100 s she ends both in
    # time; by 60 s only the first (T1, the first of two equal tasks); by 40 s neither.
    scenario = setting_a if deadline is None else setting_a.replace(deadline_s=deadline)
    team = Team(scenario.compile(Context.model_validate(TWO_POIS)), scenario)
    assert team.p_human(0, 25.0, 0.0, 0.0, 0.5) == pytest.approx(0.5 + math.sin(0.78) * math.sin(0.5)
                                                                  / (1 + math.exp(0.04 * (25 - 180))))
    assert _detections(team, team.quality(0, -1), 0.5, -1).tolist() == detect
