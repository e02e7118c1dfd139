"""The outcome hook (docs/model.md §6.7): the exact simulation's records of a whole plan, scaled, pinned by hand.

Worked example 02 (tests/data/examples): two humans, a UGV R1 and a UAV R2, three POIs. Its records
(expected.json) and the busy intervals they imply, by hand: H1 co-drives R1 to T1 over [0, 125], then R2
to T2 over [125, 185] (R2 queued behind R1 at t = 0), then captures T3 over [302.4968, 312.4968]; H2
captures T1 over [125, 135], classifies it over [135, 230] and T3 over [312.4968, 437.4968]. The horizon
H is the makespan, 437.4968 s; its quarters end at H/4 = 109.3742, H/2 = 218.7484, 3H/4 = 328.1226.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from aehrl_core.config.inputs import load_context, load_plan
from aehrl_surveillance.outcome import DIMS

from helpers import EXAMPLES

STEM = "02-queue-for-one-operator"


@pytest.fixture(scope="module")
def example(setting_a):
    context = load_context(EXAMPLES / f"{STEM}.context.json", scenario=setting_a)
    _, indexed = load_plan(EXAMPLES / f"{STEM}.plan.json", context, scenario=setting_a)
    choice = indexed.choice
    want = next(e for e in json.loads((EXAMPLES / "expected.json").read_text()) if e["stem"] == STEM)
    return context, choice, want


def rows(scenario, context, choice):
    return scenario.outcome(scenario.compile(context), choice)


def test_outcome_rows_by_hand(setting_a, example):
    context, choice, want = example
    got = rows(setting_a, context, choice)
    assert {a: r.shape[1] for a, r in got.items()} == DIMS
    h = want["makespan"]
    q = h / 4
    t1, t2, t3 = (want["tasks"][t] for t in ("T1", "T2", "T3"))
    # tasks: times / H, wait, success, expected points / 35, quality, route position, scored, slack, H
    assert got["tasks"][0, :4] == pytest.approx(np.array([125.0, 135.0, 135.0, 230.0]) / h, abs=1e-6)
    assert got["tasks"][2, :4] == pytest.approx(np.array([t3["arrive"], t3["capture_end"], t3["start"],
                                                          t3["end"]]) / h, abs=1e-6)
    assert got["tasks"][:, 4:6] == pytest.approx(np.zeros((3, 2)), abs=1e-7)  # no classification waits
    assert got["tasks"][:, 6] == pytest.approx([t1["p"], t2["p"], t3["p"]], abs=1e-6)
    assert got["tasks"][0, 7] == pytest.approx(2 * t1["p"] - 1, abs=1e-6)  # hard: 35 points
    assert got["tasks"][1, 7] == pytest.approx(15 * (2 * t2["p"] - 1) / 35, abs=1e-6)
    assert got["tasks"][:, 8:11].tolist() == [[0, 0, 0], [0, 1, 0], [1, 0, 0]]  # high (none), medium, low
    assert got["tasks"][:, 11].tolist() == [0.0, 0.0, 1.0]  # R2 visits T2 (600 m) before T3 (1131 m)
    assert got["tasks"][:, 12].tolist() == [1.0, 1.0, 1.0] and got["tasks"][:, 13].tolist() == [0.0, 0.0, 0.0]
    assert got["tasks"][:, 14] == pytest.approx([h / 3600 / 4] * 3, abs=1e-7)
    # humans: busy share per quarter, idle before the first job, last end, its hours / 4, jobs, classifications,
    # busy / H, mean success of its classifications, longest wait
    h1, h2 = got["humans"]
    assert h1[:4] == pytest.approx([1.0, (185 - q) / q, 10.0 / q, 0.0], abs=1e-6)
    assert h1[4:7] == pytest.approx([0.0, t3["capture_end"] / h, t3["capture_end"] / 3600 / 4], abs=1e-6)
    assert h1[7:12] == pytest.approx([2 * 1.0, 0.0, 195.0 / h, 0.5, 0.0], abs=1e-6)  # counts x k / j, k = 2
    assert h2[:4] == pytest.approx([0.0, (2 * q - 125) / q, (230 - 2 * q + 3 * q - t3["start"]) / q, 1.0], abs=1e-6)
    assert h2[4] == pytest.approx(125.0 / h, abs=1e-6) and h2[5] == pytest.approx(1.0, abs=1e-6)
    assert h2[7:12] == pytest.approx([2 * 1.0, 2 * 2 / 3, 230.0 / h, (t1["p"] + t3["p"]) / 2, 0.0], abs=1e-6)
    # robots: tasks x i / j, return / H, first arrival / H, expected points carried x i / total (i = 2)
    assert got["robots"][:, 0] == pytest.approx([2 / 3, 4 / 3], abs=1e-7)
    # R1 drives the 500 m back from T1 at the UGV's autonomous 6 m/s once T1's capture ends (135 s); R2 the
    # 800 sqrt(2) m back from T3 at the UAV's 15 m/s once T3's capture ends
    assert got["robots"][:, 1] == pytest.approx([(135.0 + 500.0 / 6.0) / h,
                                                 (t3["capture_end"] + 800.0 * np.sqrt(2.0) / 15.0) / h], abs=1e-6)
    assert got["robots"][:, 2] == pytest.approx([125.0 / h, 185.0 / h], abs=1e-6)
    assert got["robots"][0, 3] == pytest.approx(2 * 35 * (2 * t1["p"] - 1) / 75, abs=1e-6)


def test_outcome_waits_are_the_queueing_ones(setting_a, example):
    """Every classification by H2 made to wait: T3's image ready at 312.5 s waits for nothing, but putting
    T1's classification behind a long queue shows as a wait, exactly start - ready."""
    context, choice, _ = example
    queued = {f: np.array(a) for f, a in choice.items()}
    queued["detect"][:] = queued["detect"][0]  # H2 classifies all three
    got = rows(setting_a, context, queued)
    result = setting_a.simulate(context, setting_a.plan_from_indices(context, queued))
    recs = list(result.tasks.values())
    assert got["tasks"][:, 4] == pytest.approx([(r.start - r.capture_end) / result.makespan for r in recs],
                                               abs=1e-6)
    assert got["tasks"][:, 4].max() > 0  # T2's classification queues behind T1's


def test_a_queued_classification_by_hand(setting_a, example):
    """H2 classifies all three POIs: T2's image, ready at 195 s (R2 co-driven there over [125, 185], then an
    automatic capture of 10 s), waits for H2's classification of T1 to end at 230 s: 35 s. T2 is easy and H2
    classifies it over [230, 265], before T3's image is ready at 312.5 s, so T3 waits for nothing and the
    horizon is the example's. H1 classifies nothing: its longest wait is 0."""
    context, choice, want = example
    queued = {f: np.array(a) for f, a in choice.items()}
    queued["detect"][1] = queued["detect"][0]  # T2 to H2, not onboard
    got = rows(setting_a, context, queued)
    h = want["makespan"]
    assert got["tasks"][:, 14] == pytest.approx([h / 3600 / 4] * 3, abs=1e-7)  # the same horizon
    assert got["tasks"][1, :4] == pytest.approx(np.array([185.0, 195.0, 230.0, 265.0]) / h, abs=1e-6)
    assert got["tasks"][:, 4] == pytest.approx([0.0, 35.0 / h, 0.0], abs=1e-6)
    assert got["tasks"][:, 5] == pytest.approx([0.0, np.tanh(35.0 / 600.0), 0.0], abs=1e-6)  # over ten minutes
    assert got["humans"][:, 11] == pytest.approx([0.0, 35.0 / h], abs=1e-6)
    assert got["humans"][1, 8] == pytest.approx(2.0)  # H2 classifies every POI: twice an even split


def test_the_deadline_columns_by_hand(setting_a, example):
    """With a 200 s deadline T2's onboard classification (ending at 195 s) scores, 5 s early: slack 5/200; T1's
    (230 s) and T3's (437.5 s) come too late, T1's slack -30/200 and T3's -237.5/200 clipped to -1. Without
    a deadline every POI counts as scored and the slack is 0; the other columns do not depend on it."""
    context, choice, want = example
    free = rows(setting_a, context, choice)
    timed = rows(setting_a.replace(deadline_s=200.0), context, choice)
    assert timed["tasks"][:, 12].tolist() == [0.0, 1.0, 0.0]
    assert timed["tasks"][:, 13] == pytest.approx([-30.0 / 200.0, 5.0 / 200.0, -1.0], abs=1e-6)
    assert want["tasks"]["T3"]["end"] - 200.0 > 200.0  # T3's slack is past -1 before the clip
    assert free["tasks"][:, 12].tolist() == [1.0, 1.0, 1.0] and free["tasks"][:, 13].tolist() == [0.0, 0.0, 0.0]
    other = [c for c in range(free["tasks"].shape[1]) if c not in (12, 13)]
    np.testing.assert_array_equal(timed["tasks"][:, other], free["tasks"][:, other])
    for kind in ("humans", "robots"):
        np.testing.assert_array_equal(timed[kind], free[kind])


def test_outcome_is_invariant_to_renaming_ids(setting_a, example):
    context, choice, _ = example
    renamed = context.model_copy(update={
        "humans": [h.model_copy(update={"id": f"op-{n}"}) for n, h in enumerate(context.humans)],
        "robots": [r.model_copy(update={"id": f"bot{9 - n}"}) for n, r in enumerate(context.robots)],
        "tasks": [t.model_copy(update={"id": f"poi_{n * 7}"}) for n, t in enumerate(context.tasks)]})
    a, b = rows(setting_a, context, choice), rows(setting_a, renamed, choice)
    for kind in a:
        np.testing.assert_array_equal(a[kind], b[kind])


@pytest.mark.parametrize("name", ["setting_a", "setting_c"])
def test_outcome_rows_stay_order_one_when_the_mission_grows(name):
    """Setting (c) has 4x the team, the POIs and the mission of (a): the greedy plan's times and shares stay within
    [-1, 1.6] there as in (a); its counts are shares of an even split, from 0 to the team's size (a human who
    takes every job has k times an even split)."""
    from aehrl_core.config.scenario import load_scenario
    from aehrl_core.models.reference import reference_for

    scenario = load_scenario(name)
    for context in scenario.contexts("validation", 0, 2):
        ref = reference_for(scenario, context, "greedy")
        counts = {"humans": ([7, 8], len(context.humans)), "robots": ([0, 3], len(context.robots))}
        for kind, r in ref.outcome.items():
            columns, size = counts.get(kind, ([], 1))
            rest = np.delete(r, columns, axis=1)
            assert np.isfinite(r).all() and np.abs(rest).max() <= 1.6, (name, kind, np.abs(rest).max(0))
            assert (np.abs(r[:, columns]) <= size).all(), (name, kind)
