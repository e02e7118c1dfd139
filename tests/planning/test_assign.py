"""Planning with the simulator in the loop: augmentation, best-of-N and polish from the policy's plans.

The policy is a freshly built AeHRL4 (no training): what is tested is the machinery around it --
transforms that leave the mission unchanged, plans mapped back exactly, the best kept, determinism,
and the CLI agreeing with the API.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

import aehrl_core as ae
from aehrl_core.errors import ArgumentError
from aehrl_core.planning.assign import SYMMETRIES, Transform, TrainedPolicy, map_back, transform_context, transforms
from aehrl_core.planning.decoding import ContenderName, Decoding
from helpers import ROOT, assert_one_line_error, run_cli


@pytest.fixture(autouse=True, scope="module")
def _one_thread(one_torch_thread):
    yield


@pytest.fixture(scope="module")
def contexts(setting_a):
    return [setting_a.context("evaluation", 0, n) for n in range(2)]


@pytest.fixture(scope="module")
def network(setting_a):
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.models.hierarchy import build_policy

    config = load_hierarchy(ROOT / "hierarchies" / "aehrl4.yaml", plugins=setting_a.plugins)
    return config, build_policy(config, setting_a, setting_a.plugins, seed=0)


@pytest.fixture(scope="module")
def policy(setting_a, network):
    return TrainedPolicy(network[1], setting_a, {"model": network[0].name}, ROOT)


def _score(scenario, context, plan) -> float:
    return scenario.simulate(context, plan).expected


def _random_choice(context, rng) -> dict[str, np.ndarray]:
    k, i, j = context.sizes()
    return {"robot": rng.integers(i, size=j), "nav": rng.integers(k + 1, size=j),
            "capture": rng.integers(k + 1, size=j), "detect": rng.integers(k + 1, size=j)}


def _copies(context):
    """The 8 symmetries, a permutation alone, and a symmetry with a permutation."""
    out = [Transform(g, None) for g in range(SYMMETRIES)]
    out.append(transforms(context, 2, 7, symmetries=False)[1])
    out.append(transforms(context, 10, 7)[9])
    return out


def test_setting_a_has_its_base_at_the_centre_of_a_square(contexts):
    assert contexts[0].area[0] == contexts[0].area[1]
    assert contexts[0].base == (contexts[0].area[0] / 2, contexts[0].area[1] / 2)


@pytest.mark.parametrize("copy", range(SYMMETRIES + 2))
def test_a_transformed_context_and_the_mapped_back_plan_score_the_same(setting_a, contexts, copy):
    """By value, for random plans. Under a robot permutation the plans drive on their own: requests
    of several robots to one human at one instant (every first leg starts at t = 0) go to the lower
    robot index (docs/model.md §4.3), so reordering robots may rightly change such a plan's score; that is why
    :meth:`TrainedPolicy.assign` scores every candidate on the original context."""
    rng = np.random.default_rng(copy)
    for context in contexts:
        transform = _copies(context)[copy]
        moved = transform_context(context, transform)
        ae.load_context(moved)  # still a valid context: tasks inside the area, apart from each other and the base
        if transform.symmetry:
            assert [(t.x, t.y) for t in moved.tasks] != [(t.x, t.y) for t in context.tasks]
        for _ in range(3):
            choice = _random_choice(moved, rng)
            if transform.order is not None:
                choice["nav"][:] = 0
            here = setting_a.expected(setting_a.compile(moved), choice).score
            back = setting_a.expected(setting_a.compile(context), map_back(setting_a, choice, transform)).score
            assert back == pytest.approx(here, rel=1e-9, abs=1e-9)


def test_the_symmetries_are_the_eight_elements_of_the_dihedral_group(contexts):
    context = contexts[0]
    points = {tuple(round(v, 6) for t in transform_context(context, Transform(g, None)).tasks[:3] for v in (t.x, t.y))
              for g in range(SYMMETRIES)}
    assert len(points) == SYMMETRIES
    twice = transform_context(transform_context(context, Transform(4, None)), Transform(4, None))
    assert np.allclose([(t.x, t.y) for t in twice.tasks], [(t.x, t.y) for t in context.tasks], rtol=0, atol=1e-9)


def test_defaults_are_todays_greedy_plan(setting_a, contexts, policy, network):
    from aehrl_core.models.batch import ContextBatch

    with torch.no_grad():
        actions = network[1](ContextBatch.from_contexts(setting_a, contexts), greedy=True).actions
    greedy = network[1].plans(contexts, actions)
    assert policy.assign_many(contexts) == greedy
    assert policy.assign(contexts[0], Decoding(augment=1, samples=1, polish=0), seed=3) == greedy[0]


def test_the_hybrid_is_never_worse_than_its_greedy_plan_and_is_deterministic(setting_a, contexts, policy):
    context = contexts[0]
    greedy = _score(setting_a, context, policy.assign(context))
    augmented = policy.assign(context, Decoding(augment=9, samples=2), seed=1)
    hybrid = policy.assign(context, Decoding(augment=9, samples=2, polish=30), seed=1)
    assert _score(setting_a, context, augmented) >= greedy
    assert _score(setting_a, context, hybrid) >= _score(setting_a, context, augmented)
    assert policy.assign(context, Decoding(augment=9, samples=2, polish=30), seed=1) == hybrid


def test_assign_many_decodes_the_copies_of_every_context_in_one_batch(contexts, policy):
    many = policy.assign_many(contexts, Decoding(augment=3), seed=2)
    assert many == [policy.assign(c, Decoding(augment=3), seed=2) for c in contexts]  # greedy copies: batch-independent


def test_polish_is_the_scenarios_improver_from_the_decoded_plan_and_its_own_starts(setting_a, contexts, policy):
    context = contexts[0]
    start = setting_a.check(policy.assign(context), context).choice
    start_score = setting_a.expected(setting_a.compile(context), start).score
    for budget in (1, 40):
        polished = setting_a.improve(context, [start], seed=0, budget=budget, own_starts=True)
        assert _score(setting_a, context, setting_a.plan_from_indices(context, polished)) >= start_score
        assert setting_a.plan_from_indices(context, polished) == policy.assign(context, Decoding(polish=budget))
    one = setting_a.improve(context, [start], seed=0, budget=1, own_starts=True)
    assert setting_a.plan_from_indices(context, one) == policy.assign(context)  # one call: the start, scored


def _off(context, area, base):
    return context.model_copy(update={"area": area, "base": base})


@pytest.mark.parametrize(("area", "base", "why"), [
    ((3000.0, 2000.0), (1500.0, 1000.0), "its area 3000 x 2000 m is not square"),
    ((2000.0, 2000.0), (900.0, 1000.0), "its base (900, 1000) is not at the area's centre (1000, 1000)"),
])
def test_symmetries_that_change_the_mission_are_refused(contexts, policy, area, base, why):
    context = ae.load_context(_off(contexts[0], area, base))
    with pytest.raises(ArgumentError, match="would change this mission") as info:
        policy.assign(context, Decoding(augment=2))
    assert why in str(info.value) and "\n" not in str(info.value)
    assert policy.assign(context) is not None  # greedy alone and permutations are always allowed
    assert policy.assign(context, Decoding(augment=3, symmetries=False), seed=1) is not None


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"augment": 0}, "augment must be at least 1, got 0"),
    ({"samples": 0}, "samples must be at least 1, got 0"),
    ({"polish": -1}, "polish must be a non-negative integer, got -1"),
    ({"seed": -1}, "seed must be a non-negative integer, got -1"),
    ({"augment": True}, "augment must be at least 1, got True"),
])
def test_bad_settings_are_refused(contexts, policy, kwargs, message):
    settings = dict(kwargs)
    seed = settings.pop("seed", 0)
    with pytest.raises(ArgumentError, match=message):
        policy.assign(contexts[0], Decoding(**settings), seed=seed)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory, setting_a, network):
    from aehrl_core.train import checkpoint as ck

    out = tmp_path_factory.mktemp("run") / "aehrl4"
    out.mkdir()
    config, net = network
    ck.save_tensors(net.state_dict(), out / ck.WEIGHTS)
    ck.save_meta({"format": ck.FORMAT, "model": config.name, "setting": setting_a.name, "seed": 0,
                  "hierarchy": config.model_dump(mode="json"),
                  "scenario": setting_a.config.model_dump(mode="json")}, out / ck.META)
    return out


def test_the_cli_and_the_api_give_the_same_plan(tmp_path, contexts, checkpoint):
    ctx = tmp_path / "c.context.json"
    ctx.write_text(contexts[1].model_dump_json(), encoding="utf-8")
    proc = run_cli("assign", checkpoint, ctx, "--augment", "9", "--samples", "2", "--polish", "20", "--seed", "4",
                   "--out", tmp_path / "plan.json")
    assert proc.returncode == 0, proc.stderr
    api = ae.load_policy(checkpoint).assign(ctx, Decoding(augment=9, samples=2, polish=20), seed=4)
    assert json.loads((tmp_path / "plan.json").read_text()) == json.loads(json.dumps(api.to_data()))


@pytest.mark.parametrize(("args", "fragment"), [
    (("--augment", "0"), "--augment must be at least 1, got 0"),
    (("--samples", "0"), "--samples must be at least 1, got 0"),
    (("--polish", "-5"), "--polish must be non-negative, got -5"),
    (("--seed", "-1"), "--seed must be non-negative, got -1"),
    (("--augment", "2"), "its area 3000 x 2000 m is not square"),
])
def test_the_cli_refuses_bad_settings_in_one_line(tmp_path, contexts, checkpoint, args, fragment):
    ctx = tmp_path / "c.context.json"
    ctx.write_text(_off(contexts[0], (3000.0, 2000.0), (1500.0, 1000.0)).model_dump_json(), encoding="utf-8")
    assert_one_line_error(run_cli("assign", checkpoint, ctx, *args), fragment)


@pytest.mark.parametrize(("name", "parsed"), [
    ("runs/aehrl4", ContenderName("runs/aehrl4")),
    ("runs/aehrl4+aug8+polish1000", ContenderName("runs/aehrl4", Decoding(augment=8, polish=1000))),
    ("a/b/AeHRL4-setting_a-s0+polish50+samples4+aug16",
     ContenderName("a/b/AeHRL4-setting_a-s0", Decoding(augment=16, samples=4, polish=50))),
])
def test_contender_names_parse(name, parsed):
    assert ContenderName.parse(name) == parsed


@pytest.mark.parametrize(("name", "fragment"), [
    ("runs/aehrl4+aug0", "'+aug0' must be at least 1"),
    ("runs/aehrl4+aug8+aug4", "'+aug' given twice"),
    ("runs/aehrl4+best4", "unknown setting '+best4'"),
    ("runs/aehrl4+aug", "unknown setting '+aug'"),
    ("runs/+aug8", "no run path"),
])
def test_bad_contender_names_are_refused_in_one_line(name, fragment):
    with pytest.raises(ArgumentError) as info:
        ContenderName.parse(name)
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_evaluate_takes_a_learned_contender_with_test_time_settings(tmp_path, setting_a, checkpoint):
    """``aehrl evaluate RUN+aug2+polish20 RUN greedy``: the hybrid row beside its own greedy row, on the
    same contexts; the hybrid is never below it, and its label says what it did."""
    from aehrl_core.evaluate.contenders import resolve_contenders
    from aehrl_core.evaluate.runner import evaluate

    hybrid = f"{checkpoint}+aug2+polish20"
    contenders = resolve_contenders([hybrid, str(checkpoint)], setting_a.plugins)
    assert [(c.label, c.decoding) for c in contenders] == [
        ("AeHRL4+aug2+polish20", Decoding(augment=2, polish=20)), ("AeHRL4", Decoding())]
    assert contenders[0].key("setting_a", 0) != contenders[1].key("setting_a", 0)
    report = evaluate([hybrid, str(checkpoint)], setting_a, episodes=3, out=tmp_path / "e.json", progress=False,
                      tracking=False)
    rows = {r["label"]: r for r in report["contenders"]}
    mine, plain = rows["AeHRL4+aug2+polish20"]["per_context"], rows["AeHRL4"]["per_context"]
    assert all(a >= b - 1e-9 for a, b in zip(mine["expected"], plain["expected"]))
