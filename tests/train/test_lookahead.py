"""Lookahead (docs/training.md, "Both cores"): an iteration samples the next one's plans before its update, so the
simulator workers score them while the policy learns. The schedule is fixed: the same seed gives the same curve, with
or without workers; a snapshot taken with plans in flight resumes exactly; the iteration before a validation does not
look ahead, so a checkpoint holds no plans in flight; and off, the trainer samples, simulates and updates in turn."""

from __future__ import annotations

import pytest
import torch

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.models.hierarchy import build_policy
from aehrl_core.plugins import default_plugins
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.rollout import Scorer
from aehrl_core.train.trainer import PPOTrainer
from helpers import TINY, WP_SMALL

SETTINGS = {**{k: v for k, v in TINY.items() if "." not in k}, "batch_contexts": 3, "samples_per_context": 3,
            "minibatch": 9, "context_pool": 9, "validate_every": 4, "iterations": 8}
TIMED = ("time/", "throughput/")


def _trainer(scorer_workers: int = 0, **config) -> tuple[PPOTrainer, Scorer]:
    plugins = default_plugins()
    scenario = ae.load_scenario("setting_a")
    policy = build_policy(load_hierarchy(WP_SMALL), scenario, plugins, seed=0)
    scorer = Scorer(scenario, scorer_workers)
    return PPOTrainer(policy, scenario, PPOConfig(**{**SETTINGS, **config}), seed=0, scorer=scorer), scorer


def _untimed(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if not k.startswith(TIMED)} for row in rows]


def _run(trainer: PPOTrainer, iterations: int) -> list[dict]:
    return _untimed([trainer.iteration() for _ in range(iterations)])


def test_the_iteration_before_a_validation_and_the_last_do_not_look_ahead():
    trainer, _ = _trainer()
    assert [it for it in range(8) if trainer.looks_ahead(it)] == [0, 1, 2, 4, 5, 6]
    off, _ = _trainer(lookahead=False)
    assert not any(off.looks_ahead(it) for it in range(8))


def test_the_same_seed_gives_the_same_curve_with_and_without_workers(one_torch_thread):
    here, _ = _trainer()
    trainer, scorer = _trainer(2)
    with scorer:
        assert _run(trainer, 6) == _run(here, 6)
        assert trainer._ahead is not None  # plans of iteration 6 in flight


def test_a_snapshot_with_plans_in_flight_resumes_exactly(one_torch_thread):
    whole, _ = _trainer()
    rows = _run(whole, 6)
    part, _ = _trainer()
    _run(part, 1)
    state = part.state_dict()
    assert int(state["ahead"]["iteration"]) == 1
    resumed, _ = _trainer()
    resumed.load_state_dict(state)
    assert _run(resumed, 5) == rows[1:]
    want, got = whole.policy.state_dict(), resumed.policy.state_dict()
    assert all(torch.equal(want[k], got[k]) for k in want)


def test_lookahead_learns_from_plans_of_the_policy_one_update_before(one_torch_thread):
    ahead, _ = _trainer()
    turns, _ = _trainer(lookahead=False)
    first, second = _run(ahead, 2), _run(turns, 2)
    assert first[0] == second[0]  # nothing in flight before the first update
    assert first[1]["train/score_mean"] != second[1]["train/score_mean"]  # sampled before the first update
    assert first[1]["train/kl"] != pytest.approx(0.0, abs=1e-12)
