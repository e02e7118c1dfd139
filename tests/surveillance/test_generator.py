"""The scenario generator pinned by value (docs/model.md §2.2): a seed means the same context everywhere.

The numbers below were drawn once, independently of the generator, with numpy alone, following
docs/decisions.md ("Contexts and streams"): ``SeedSequence(seed, spawn_key=(split, index))`` (train 0,
validation 1, evaluation 2) into a PCG64 ``Generator``; then the cognitive tiers (``integers(0, 3, k)``) and
one uniform value per human in its tier, the skill tiers and values likewise, the robot types (``integers(0, 2, i)``: uav, ugv),
the POIs (``uniform(0, 1, (j, 2)) * 2000``) and the difficulties (``integers(0, 3, j)``: easy, medium,
hard). A change of draw order, of stream, or of tier ranges changes these numbers.
"""

from __future__ import annotations

import pytest

#: (split, seed, index) -> first humans (cognitive, skill), all robot types, first POIs (x, y), first difficulties
PINNED = {
    ("evaluation", 0, 0): {
        "humans": [(0.04601488914763004, 0.7010422556137103), (0.2343235159407882, 0.5479778658306709),
                   (0.6837440189045056, 0.7220045780943647)],
        "robots": ["ugv", "ugv", "uav", "ugv", "ugv", "uav", "ugv"],
        "tasks": [(1866.3490005656188, 671.718458675782), (173.72232619737304, 1117.6902338721447),
                  (44.91585051609426, 1475.908048217071)],
        "difficulty": ["easy", "medium", "hard", "easy", "easy"],
    },
    ("train", 3, 17): {
        "humans": [(0.5448768457428694, 0.6108468101873884), (0.11170925889512873, 0.3940407912165561),
                   (0.744263850300149, 0.21346270116785082)],
        "robots": ["ugv", "ugv", "uav", "uav", "ugv", "uav", "uav"],
        "tasks": [(1943.6176955386238, 1558.8766163618027), (1392.4257767176887, 512.1185694959019),
                  (8.488146633271354, 930.5706488472008)],
        "difficulty": ["medium", "hard", "easy", "hard", "medium"],
    },
    ("validation", 0, 5): {
        "humans": [(0.6230736554767315, 0.2823598760883723), (0.05488317291140286, 0.36539071142680846),
                   (0.6648809580308671, 0.629441950453334)],
        "robots": ["uav", "uav", "uav", "uav", "uav", "uav", "ugv"],
        "tasks": [(1020.1249161977555, 39.19631717601702), (247.5524109068328, 226.975431298037),
                  (1296.1014247854303, 1267.3680162247983)],
        "difficulty": ["medium", "easy", "medium", "easy", "medium"],
    },
}


@pytest.mark.parametrize("key", list(PINNED), ids=lambda k: f"{k[0]}-{k[1]}-{k[2]}")
def test_a_seed_gives_the_pinned_context(setting_a, key):
    want = PINNED[key]
    context = setting_a.context(*key)
    assert context.area == (2000.0, 2000.0) and context.base == (1000.0, 1000.0)
    assert [h.id for h in context.humans] == ["H1", "H2", "H3", "H4", "H5"]
    assert [r.id for r in context.robots] == [f"R{n}" for n in range(1, 8)]
    assert [t.id for t in context.tasks] == [f"T{n}" for n in range(1, 51)]
    # floats to 1e-12 relative: numpy's vectorised and scalar uniform may differ in the last bit
    assert [(h.cognitive, h.skill) for h in context.humans[:3]] == [
        (pytest.approx(c, rel=1e-12), pytest.approx(s, rel=1e-12)) for c, s in want["humans"]]
    assert [r.type for r in context.robots] == want["robots"]
    assert [(t.x, t.y) for t in context.tasks[:3]] == [
        (pytest.approx(x, rel=1e-12), pytest.approx(y, rel=1e-12)) for x, y in want["tasks"]]
    assert [t.difficulty for t in context.tasks[:5]] == want["difficulty"]


def test_splits_and_indices_are_disjoint_streams(setting_a):
    # same seed and index, other split; same split, neighbouring index: other contexts
    first = setting_a.context("evaluation", 0, 0).humans[0].cognitive
    assert setting_a.context("train", 0, 0).humans[0].cognitive != pytest.approx(first)
    assert setting_a.context("validation", 0, 0).humans[0].cognitive != pytest.approx(first)
    assert setting_a.context("evaluation", 0, 1).humans[0].cognitive != pytest.approx(first)
    assert setting_a.context("evaluation", 1, 0).humans[0].cognitive != pytest.approx(first)
