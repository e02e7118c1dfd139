"""The upper bound on a context's score: by value, with a deadline, and above every plan."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

import aehrl_core as ae
from aehrl_core.domain.context import Context
from aehrl_core.planning.decoding import Decoding
from aehrl_surveillance.human import WORKLOAD_MAX, PaperHumanModel, workload
from helpers import TINY

# H1 (h_c 0.5, h_s 0.7: high operator tier), H2 (h_c 0.7, h_s 0.2: low tier), one UGV, two POIs.
# The UGV's columns in play are auto, high (H1) and low (H2): speeds 6, 9, 4 m/s; qualities
# upper_medium, high, medium. The best image is "high" (H1 co-captures).
TEAM = {"area": [2000.0, 2000.0], "base": [0.0, 0.0],
        "humans": [{"id": "H1", "cognitive": 0.5, "skill": 0.7}, {"id": "H2", "cognitive": 0.7, "skill": 0.2}],
        "robots": [{"id": "R1", "type": "ugv"}],
        "tasks": [{"id": "T1", "x": 900.0, "y": 0.0, "difficulty": "easy"},
                  {"id": "T2", "x": 0.0, "y": 1800.0, "difficulty": "hard"}]}


def _fs(t_bar: float) -> float:
    return 1.0 / (1.0 + math.exp(0.04 * (t_bar - 180.0)))


# H1 is the stronger classifier: sin(0.5) sin(0.7) = 0.479426 * 0.644218 = 0.308854 against
# H2's sin(0.7) sin(0.2) = 0.644218 * 0.198669 = 0.127986; at E_w's peak (1.003702) 0.309998.
H1_GAIN = math.sin(0.5) * math.sin(0.7) * (5.31 ** 2 / (4 * 4.08) - 0.724)
# T1 easy, high image: t_bar 15 s, F_s = 1 / (1 + e^-6.6) = 0.998641, P = 0.5 + 0.309998 * 0.998641
# = 0.809577 beats onboard 0.8: 15 (2 * 0.809577 - 1) = 9.28731.
T1_HUMAN = 15 * (2 * (0.5 + H1_GAIN * _fs(15.0)) - 1)
# T2 hard, high image: t_bar 95 s, F_s = 1 / (1 + e^-3.4) = 0.967705, P = 0.799987 beats onboard 0.4:
# 35 (2 * 0.799987 - 1) = 20.9991.
T2_HUMAN = 35 * (2 * (0.5 + H1_GAIN * _fs(95.0)) - 1)


@pytest.fixture(scope="module")
def team():
    return Context.model_validate(TEAM)


def test_workload_peak_is_just_above_one_and_bounds_the_curve():
    assert WORKLOAD_MAX == pytest.approx(1.003702, abs=1e-6)
    assert all(workload(n / 10000) <= WORKLOAD_MAX for n in range(10001))
    assert workload(5.31 / 8.16) == pytest.approx(WORKLOAD_MAX)


def test_bound_by_hand_on_a_two_poi_context(setting_a, team):
    assert H1_GAIN == pytest.approx(0.309998, abs=1e-6)
    assert T1_HUMAN == pytest.approx(9.28731, abs=1e-5) and T2_HUMAN == pytest.approx(20.9991, abs=1e-4)
    assert setting_a.upper_bound(team) == pytest.approx(T1_HUMAN + T2_HUMAN, rel=1e-12)
    assert setting_a.upper_bound(team) == pytest.approx(30.2864, abs=1e-3)


def test_bound_respects_the_deadline(setting_a, team):
    # Top speed 9 m/s (H1 co-driving): T1 (900 m) captured by 100 + 10 = 110 s, T2 (1800 m) by 210 s.
    cases = {
        124.0: 15 * (2 * 0.8 - 1),  # T1: only onboard fits (a human ends at 110 + 15 = 125 s): 9.0; T2 never
        200.0: T1_HUMAN,  # T1 classified by H1 at best; T2 not even captured in time: 0
        250.0: T1_HUMAN,  # T2 captured, but onboard at best 0.4 loses points: a plan finishes it late, 0
        304.9: T1_HUMAN,  # H1 on T2's high image ends at 210 + 95 = 305 s
        305.0: T1_HUMAN + T2_HUMAN,  # ending exactly at the deadline still scores
    }
    for deadline, expected in cases.items():
        assert setting_a.replace(deadline_s=deadline).upper_bound(team) == pytest.approx(expected), deadline
    assert setting_a.replace(deadline_s=1.0).upper_bound(team) == 0.0


def test_no_ceiling_no_bound(setting_a, team):
    """A human model without ``ceiling`` (a plugin the bound cannot see into) gives no bound, not a wrong one."""
    scenario = setting_a.replace()
    scenario.human_model = SimpleNamespace(for_humans=PaperHumanModel().for_humans)
    assert scenario.upper_bound(team) is None


#: (baseline, budget, every how many contexts): greedy (34 ms a plan) and the search (70 ms at 60
#: calls) on a subset keep the test near 10 s on a shared 2-core machine
BASELINES = (("random", None, 1), ("greedy", None, 2), ("local_search", 60, 10))


def _score(scenario, context, compiled, plan) -> float:
    indexed = scenario.check(plan, context)
    return scenario.expected(compiled, indexed.choice, indexed.routes).score


def _baseline_scores(scenario, contexts, baselines=BASELINES):
    """Yield ``(context index, baseline, expected score, bound)``."""
    for n, context in enumerate(contexts):
        compiled = scenario.compile(context)
        bound = scenario.upper_bound(context, compiled)
        for name, budget, every in baselines:
            if n % every == 0:
                plan = scenario.plugins.baselines.get(name)(scenario, context, seed=n, budget=budget)
                yield n, name, _score(scenario, context, compiled, plan), bound


def test_bound_is_above_every_baseline_plan(setting_a):
    ratios: dict[str, list[float]] = {}
    for n, name, score, bound in _baseline_scores(setting_a, setting_a.contexts("evaluation", 0, 300)):
        assert score <= bound + 1e-9, (n, name, score, bound)
        ratios.setdefault(name, []).append(score / bound)
    assert [len(ratios[name]) for name, _, _ in BASELINES] == [300, 150, 30]
    greedy = ratios["greedy"]
    assert max(greedy) < 1.0 and sum(greedy) / len(greedy) > 0.5  # a bound, and not a loose one


def test_bound_with_a_deadline_is_above_every_baseline_plan(setting_a):
    # 120 s: a UAV co-driven by a high-tier operator (22 m/s) reaches 1,210 m in time to capture, a
    # human classification takes 15 s or more after that; far POIs drop out of the bound
    scenario = setting_a.replace(deadline_s=120.0)
    contexts = list(scenario.contexts("evaluation", 0, 40))
    for n, name, score, bound in _baseline_scores(scenario, contexts, BASELINES[:2]):
        assert score <= bound + 1e-9, (n, name, score, bound)
    assert all(scenario.upper_bound(c) < setting_a.upper_bound(c) for c in contexts[:5])


@pytest.mark.slow(seconds=9)
def test_bound_is_above_every_plan_of_a_trained_policy(setting_a, tmp_path):
    """One PPO iteration of AeHRL4 (a policy that decodes real plans, not a good one) on 100 contexts."""
    trained = ae.train_model("aehrl4", "setting_a", iterations=1, out=tmp_path / "ck", tracking=False,
                             progress=False, overrides=TINY)
    policy = ae.load_policy(trained.out)
    contexts = list(setting_a.contexts("evaluation", 0, 100))
    for n, (context, plan) in enumerate(zip(contexts, policy.assign_many(contexts, Decoding(samples=4), seed=0))):
        compiled = setting_a.compile(context)
        score, bound = _score(setting_a, context, compiled, plan), setting_a.upper_bound(context, compiled)
        assert score <= bound + 1e-9, (n, score, bound)
