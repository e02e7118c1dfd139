"""The physics fidelity (docs/model.md §5): leg times from a pymunk world, close to the kinematic ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.baselines.random import random_choice
from aehrl_surveillance.physics import PhysicsConfig, physics_legs
from aehrl_surveillance.simulator import kinematic_legs

CONFIG = PhysicsConfig()
AUTO = -1


def line_context(setting_a, robot_type: str, xs: list[float]):
    """One robot at base (1000, 1000) and POIs on the line y = 1000 at ``xs``."""
    context = ae.load_context({
        "area": [2000.0, 2000.0], "base": [1000.0, 1000.0],
        "humans": [{"id": "H1", "cognitive": 0.4, "skill": 0.7}],  # a high-tier operator
        "robots": [{"id": "R1", "type": robot_type}],
        "tasks": [{"id": f"T{n + 1}", "x": x, "y": 1000.0, "difficulty": "easy"} for n, x in enumerate(xs)],
    }, scenario=setting_a)
    return setting_a.compile(context)


def extra(compiled, routes, config=CONFIG) -> list[list[float]]:
    """Physics minus kinematic time of every leg, all auto."""
    nav = [AUTO] * len(compiled.difficulty)
    return [[p - k for p, k in zip(pr, kr)]
            for pr, kr in zip(physics_legs(compiled, routes, nav, config), kinematic_legs(compiled, routes, nav))]


def random_plan(setting_a, index: int):
    context = setting_a.context("evaluation", 0, index)
    return setting_a.compile(context), random_choice(setting_a, context, np.random.default_rng(index))


def plan_legs(setting_a, compiled, choice) -> tuple[list[list[float]], list[list[float]]]:
    """Physics and kinematic legs of a plan given as index arrays, on its default routes."""
    robot, nav = np.asarray(choice["robot"]).tolist(), (np.asarray(choice["nav"]) - 1).tolist()
    routes = setting_a.routes_for(compiled, robot)
    return physics_legs(compiled, routes, nav, setting_a.config.physics), kinematic_legs(compiled, routes, nav)


def test_physics_legs_have_the_kinematic_shape_and_take_a_little_longer(setting_a):
    compiled, choice = random_plan(setting_a, 0)
    robot = np.asarray(choice["robot"])
    choice = {**choice, "robot": np.where(robot == 0, 1, robot)}  # robot 0 has no tasks: it stays at the base
    physics, kinematic = plan_legs(setting_a, compiled, choice)
    assert [len(leg) for leg in physics] == [len(leg) for leg in kinematic]
    assert physics[0] == kinematic[0] == [0.0]
    for r, (p, k) in enumerate(zip(physics, kinematic)):
        if r == 0:
            continue
        kind = compiled.robot_types[r]
        turn = math.pi / CONFIG.turn_rate + 2.0 if kind.turns_in_place else 0.0
        climb = 30.0 if kind.flies else 0.0  # take-off on the first leg, landing on the last
        for n, (pl, kl) in enumerate(zip(p, k)):
            allowance = 10.0 + turn + (climb if n in (0, len(k) - 1) else 0.0)
            assert 0.0 < pl - kl < allowance, (r, n, pl, kl)


def test_speed_follows_the_nav_operator_tier_and_the_return_is_auto(setting_a):
    compiled = line_context(setting_a, "ugv", [1600.0])
    tier = compiled.operator_tier[0]
    assert tier == 2
    human_out, human_back = physics_legs(compiled, [[0]], [0], CONFIG)[0]
    auto_out, auto_back = physics_legs(compiled, [[0]], [AUTO], CONFIG)[0]
    assert 0.0 < human_out - 600.0 / compiled.speeds[0][tier] < 10.0
    assert 0.0 < auto_out - 600.0 / compiled.speeds[0][1] < 10.0
    assert human_back == pytest.approx(auto_back, abs=2 * CONFIG.dt)


def test_ugv_turns_in_place_when_its_direction_reverses(setting_a):
    compiled = line_context(setting_a, "ugv", [1300.0])
    out, back = extra(compiled, [[0]])[0]  # it starts facing +x: east without a turn, back west after a half turn
    turn = back - out
    assert math.pi / CONFIG.turn_rate <= turn < math.pi / CONFIG.turn_rate + 2.0
    faster = PhysicsConfig(turn_rate=2.0 * CONFIG.turn_rate)
    out2, back2 = extra(compiled, [[0]], faster)[0]
    assert out2 == out and back2 - out2 < turn


def test_ugv_driving_on_in_the_same_direction_needs_no_turn(setting_a):
    compiled = line_context(setting_a, "ugv", [1300.0, 1600.0])
    first, second, _ = extra(compiled, [[0, 1]])[0]
    assert second == pytest.approx(first, abs=0.2)


def test_uav_takes_off_once_and_lands_once(setting_a):
    compiled = line_context(setting_a, "uav", [1300.0, 1600.0, 1900.0])
    low = extra(compiled, [[0, 1, 2]])[0]
    high = extra(compiled, [[0, 1, 2]], PhysicsConfig(hover_altitude=60.0))[0]
    rise = 30.0 / CONFIG.climb_rate
    assert low[0] > CONFIG.hover_altitude / CONFIG.climb_rate and low[-1] > CONFIG.hover_altitude / CONFIG.climb_rate
    assert high[1:3] == low[1:3]  # the legs between POIs fly at hover altitude
    assert max(low[1:3]) < 5.0
    assert high[0] - low[0] == pytest.approx(rise, abs=0.5)
    assert high[-1] - low[-1] == pytest.approx(rise, abs=0.5)


def test_uav_does_not_turn(setting_a):
    compiled = line_context(setting_a, "uav", [1300.0])
    out, back = extra(compiled, [[0]])[0]  # take-off on the way out, landing on the way back
    assert back == pytest.approx(out, abs=0.5)


def test_physics_is_deterministic(setting_a):
    compiled, choice = random_plan(setting_a, 1)
    first, _ = plan_legs(setting_a, compiled, choice)
    again, _ = plan_legs(setting_a, setting_a.compile(compiled.context), choice)
    assert first == again  # exactly: no randomness, nothing carried between calls


@pytest.mark.slow(seconds=27)
def test_spec_5_physics_expected_score_within_two_percent_of_the_points(setting_a):
    """Mean |physics - kinematic| expected score over 50 setting-a contexts with random plans <= 2 % of the points."""
    gaps, points, differ = [], [], 0
    for index in range(50):  # the bound of docs/model.md §5 is over 50 contexts
        compiled, choice = random_plan(setting_a, index)
        kinematic, _ = setting_a.expected(compiled, choice, fidelity="kinematic")
        physics, _ = setting_a.expected(compiled, choice, fidelity="physics")
        gaps.append(abs(physics - kinematic))
        points.append(compiled.total_points)
        differ += physics != kinematic
    assert differ > 0  # close, not equal
    assert len(gaps) == 50 and np.mean(gaps) <= 0.02 * np.mean(points), (np.mean(gaps), np.mean(points))
