"""Training on a setting that draws its team sizes per context (docs/model.md §2.2, §6.5): every iteration's batch is
one size, drawn from the pool by the run's seed and taken in turn from that size's contexts; validation covers
the sizes and scores each alone; a run is seeded and resumes exactly, the imitation warm start included."""

from __future__ import annotations

import collections
import json

import pytest
import torch

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.errors import ArgumentError
from aehrl_core.models.batch import team_size
from aehrl_core.models.hierarchy import build_policy
from aehrl_core.plugins import default_plugins
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.rollout import Scorer
from aehrl_core.train.trainer import PPOTrainer
from helpers import ROOT, TINY, WP_SMALL

SIZES = {(2, 2, 6), (3, 3, 8), (4, 4, 10)}  #: the three levels of the scenario below


@pytest.fixture(scope="module")
def ranges(tmp_path_factory):
    path = tmp_path_factory.mktemp("scenario") / "small_mix.yaml"
    path.write_text("type: surveillance\nname: small_mix\nhumans: {min: 2, max: 4}\nrobots: {min: 2, max: 4}\n"
                    "tasks: {min: 6, max: 10}\n")
    return path


def _trainer(scenario, seed: int = 0, **config) -> PPOTrainer:
    plugins = default_plugins()
    scenario = ae.load_scenario(scenario)
    hierarchy = load_hierarchy(ROOT / "hierarchies" / "aehrl4.yaml", plugins=plugins)
    settings = {**{k: v for k, v in TINY.items() if "." not in k}, "iterations": 40, **config}
    policy = build_policy(hierarchy, scenario, plugins, seed=seed)
    return PPOTrainer(policy, scenario, PPOConfig(**settings), seed=seed, scorer=Scorer(scenario, 0))


def _batches(trainer, iterations):
    return [trainer.contexts(it) for it in range(iterations)]


def test_each_batch_is_one_size_drawn_by_the_seed_and_taken_in_turn(ranges):
    trainer = _trainer(ranges, context_pool=12, batch_contexts=2)
    batches = _batches(trainer, 30)
    sizes = [{team_size(c) for c in contexts} for _, contexts in batches]
    assert all(len(s) == 1 for s in sizes) and set.union(*sizes) == SIZES
    # each size's pool contexts in turn: over its iterations, every one used as often as the others (give or take one)
    used = collections.defaultdict(collections.Counter)
    for (keys, contexts), (size,) in zip(batches, sizes):
        used[size].update(k[2] for k in keys)
    pool = [team_size(c) for c in trainer.scenario.contexts("train", 0, 12)]
    for size, counts in used.items():
        assert set(counts) <= {n for n, s in enumerate(pool) if s == size}
        assert max(counts.values()) - min(counts.values()) <= 1
    assert [k for k, _ in _batches(_trainer(ranges, context_pool=12, batch_contexts=2), 30)] == [k for k, _ in batches]
    assert [k for k, _ in _batches(_trainer(ranges, seed=1, context_pool=12, batch_contexts=2), 30)] != \
        [k for k, _ in batches]
    # nothing of the draws is state: a trainer asked for iteration 25 first (a resumed run) gets the same batch
    assert _trainer(ranges, context_pool=12, batch_contexts=2).contexts(25)[0] == batches[25][0]


def test_a_fixed_setting_cycles_its_pool_in_order():
    trainer = _trainer("setting_a", context_pool=5, batch_contexts=2)
    assert [[k[2] for k in keys] for keys, _ in _batches(trainer, 4)] == [[0, 1], [2, 3], [4, 0], [1, 2]]


def test_without_a_pool_several_sizes_are_refused_before_the_run_starts(tmp_path, ranges):
    with pytest.raises(ArgumentError, match="small_mix draws its team sizes per context .* context_pool"):
        _trainer(ranges, batch_contexts=4)
    with pytest.raises(ArgumentError, match="context_pool"):
        ae.train_model("aehrl4", ranges, iterations=1, out=tmp_path / "run", tracking=False,
                       overrides={**TINY, "batch_contexts": 4}, progress=False)
    assert not (tmp_path / "run").exists()
    assert _trainer(ranges, batch_contexts=1).contexts(3)[0] == [("train", 0, 3)]  # one context a batch is one size


def test_validation_covers_every_size_and_scores_each_alone(ranges):
    trainer = _trainer(ranges, context_pool=6, validation_contexts=6)
    keys, contexts = trainer.validation_set()
    assert collections.Counter(team_size(c) for c in contexts) == {s: 2 for s in SIZES}
    assert keys == sorted(keys) and all(k[0] == "validation" for k in keys)
    metrics = trainer.validate()
    fixed = _trainer("setting_a", validation_contexts=2).validate()
    assert sorted(metrics) == sorted(fixed)
    assert -1.0 <= metrics["val/normalised_mean"] <= 1.0


#: a pool of the three sizes; schedules that do not depend on the run's length, so a shorter run is a prefix
POOL = {**TINY, "context_pool": 6, "batch_contexts": 2, "validate_every": 2, "lr_schedule": "constant",
        "entropy_final": None}


def _train(tmp_path, scenario, name, iterations, hierarchy="aehrl4", **overrides):
    settings = {**POOL, **overrides}
    return ae.train_model(hierarchy, scenario, iterations=iterations, seed=0, out=tmp_path / name, tracking=False,
                          overrides=settings, progress=False).out


@pytest.mark.slow(seconds=15)
def test_a_whole_plan_run_on_several_sizes_is_seeded_and_resumes_exactly(tmp_path, ranges, one_torch_thread):
    whole = _train(tmp_path, ranges, "whole", 4, load_hierarchy(WP_SMALL))
    part = _train(tmp_path, ranges, "part", 2, load_hierarchy(WP_SMALL))
    resumed = ae.train_model(iterations=4, tracking=False, overrides=POOL, progress=False, resume=part).out
    want, got = torch.load(whole / "model.pt", weights_only=True), torch.load(resumed / "model.pt", weights_only=True)
    assert all(torch.equal(want[k], got[k]) for k in want)
    rows = [json.loads(line) for line in (whole / "metrics.jsonl").read_text().splitlines()]
    again = [json.loads(line) for line in (resumed / "metrics.jsonl").read_text().splitlines()]
    assert [r["train/score_mean"] for r in again] == [r["train/score_mean"] for r in rows]
    assert [r["val/normalised_mean"] for r in again if "val/normalised_mean" in r] == \
        [r["val/normalised_mean"] for r in rows if "val/normalised_mean" in r]


@pytest.mark.slow(seconds=10)
def test_the_warm_start_learns_each_size_from_its_own_plans_and_resumes(tmp_path, ranges, one_torch_thread):
    warm = {"imitation.iterations": 3, "imitation.budget": 5, "imitation.minibatch": 4}
    run = _train(tmp_path, ranges, "warm", 3, **warm)
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [r["imitation/buffer"] for r in rows] == [2.0, 4.0, 6.0]
    part = _train(tmp_path, ranges, "part", 2, **warm)
    buffered = torch.load(part / "checkpoint.pt", weights_only=True)["trainer"]["imitation"]["choices"]["robot"]
    assert isinstance(buffered, list) and len({len(plan) for plan in buffered}) == 2  # two sizes in the buffer
    resumed = ae.train_model(iterations=3, tracking=False, overrides={**POOL, **warm}, progress=False, resume=part).out
    want, got = torch.load(run / "model.pt", weights_only=True), torch.load(resumed / "model.pt", weights_only=True)
    assert all(torch.equal(want[k], got[k]) for k in want)
