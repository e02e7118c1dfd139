"""Team sizes drawn per context (docs/model.md §2.2): one size level scales every range of a setting, drawn
first from the context's own generator; a setting without ranges draws no level, so its contexts stay what
they were (the pinned draws of test_generator.py)."""

from __future__ import annotations

import collections

import pytest

import aehrl_core as ae
from aehrl_core.domain.streams import context_rng
from aehrl_surveillance.generator import generate_context, team_sizes


@pytest.fixture(scope="module")
def mix():
    return ae.load_scenario("setting_mix")


def sizes(context) -> tuple[int, int, int]:
    return len(context.humans), len(context.robots), len(context.tasks)


def test_one_level_scales_every_range_from_a_to_c(mix):
    seen = collections.Counter(sizes(mix.context("train", 0, n)) for n in range(300))
    assert set(seen) == {(h, 7 + (2 * (h - 5) * 17 + 15) // 30, 10 * h) for h in range(5, 21)}  # 16 levels
    assert (5, 7, 50) in seen and (20, 24, 200) in seen and (10, 13, 100) in seen  # (a), (c), and (b)'s size
    assert min(seen.values()) > 5  # each level about 1/16 of the contexts


def test_the_level_is_the_first_draw_of_the_contexts_own_generator(mix):
    rng = context_rng("evaluation", 4, 11)
    level = int(rng.integers(0, 16))
    want = generate_context(rng, humans=5 + level, robots=7 + (2 * level * 17 + 15) // 30, tasks=50 + 10 * level,
                            area=(2000.0, 2000.0), robot_types=["uav", "ugv"])
    assert mix.context("evaluation", 4, 11) == want


def test_a_seed_and_index_give_the_same_sizes_and_context(mix):
    first = [mix.context("validation", 2, n).model_dump() for n in range(6)]
    assert [mix.context("validation", 2, n).model_dump() for n in range(6)] == first
    assert first[0] != mix.context("validation", 3, 0).model_dump()


def test_a_fixed_setting_draws_no_level(setting_a):
    want = generate_context(context_rng("train", 3, 17), humans=5, robots=7, tasks=50, area=(2000.0, 2000.0),
                            robot_types=["uav", "ugv"])
    assert setting_a.context("train", 3, 17) == want
    assert team_sizes(None, {"humans": 5, "robots": 7, "tasks": 50}) == {"humans": 5, "robots": 7, "tasks": 50}


class Level:
    """A generator stand-in whose one draw is the given level (and which checks how many levels it offers)."""

    def __init__(self, level: int, levels: int) -> None:
        self.level, self.levels = level, levels

    def integers(self, low: int, high: int) -> int:
        assert (low, high) == (0, self.levels)
        return self.level


def test_the_narrowest_range_sets_the_levels_and_the_others_round_halves_up():
    counts = {"humans": (2, 4), "robots": 3, "tasks": (10, 15)}  # 3 levels: humans' 2, 3, 4
    assert [team_sizes(Level(n, 3), counts) for n in range(3)] == [
        {"humans": 2, "robots": 3, "tasks": 10}, {"humans": 3, "robots": 3, "tasks": 13},  # 12.5 rounds to 13
        {"humans": 4, "robots": 3, "tasks": 15}]


def test_the_ranges_round_trip_through_a_saved_config(mix):
    from aehrl_core.config.scenario import rebuild_scenario
    from aehrl_core.plugins import default_plugins

    saved = mix.config.model_dump(mode="json")
    assert saved["humans"] == {"min": 5, "max": 20} and saved["tasks"] == {"min": 50, "max": 200}
    assert rebuild_scenario(saved, default_plugins()).context("train", 0, 5) == mix.context("train", 0, 5)
    assert ae.load_scenario("setting_a").config.model_dump(mode="json")["humans"] == 5  # a count stays a number
