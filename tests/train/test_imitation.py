"""The imitation warm start: the teacher's plans as index arrays, learning them, and resuming it exactly."""

from __future__ import annotations

import io

import numpy as np
import pytest
import torch

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.errors import ConfigError
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.hierarchy import build_policy
from aehrl_core.plugins import default_plugins
import aehrl_core.train.imitation as imitation_module
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.imitation import teach
from aehrl_core.train.rollout import Scorer
from aehrl_core.train.run import resolve_trainer
from aehrl_core.train.trainer import PPOTrainer
from helpers import ROOT

TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
        "workers": 0, "threads": 1}


def _trainer(imitation: dict, seed: int = 3) -> PPOTrainer:
    plugins = default_plugins()
    scenario = ae.load_scenario("setting_a")
    hierarchy = load_hierarchy(ROOT / "hierarchies" / "aehrl4.yaml", plugins=plugins)
    config = PPOConfig(**TINY, iterations=6, imitation=imitation)
    policy = build_policy(hierarchy, scenario, plugins, seed=seed)
    return PPOTrainer(policy, scenario, config, seed=seed, scorer=Scorer(scenario, 0))


def _untimed(m: dict) -> dict:
    return {k: v for k, v in m.items() if not k.startswith(("time/", "throughput/"))}


def test_the_teachers_index_arrays_simulate_to_the_score_of_its_plan():
    scenario = ae.load_scenario("setting_a")
    keys = [("train", 0, n) for n in range(3)]
    for key, choice in zip(keys, teach(scenario, [(k, "local_search", 40, 7, None) for k in keys])):
        context = scenario.context(*key)
        plan = scenario.plugins.baselines.get("local_search")(scenario, context, seed=7, budget=40)
        want = scenario.simulate(context, plan).expected
        assert scenario.expected(scenario.compile(context), choice).score == pytest.approx(want, abs=1e-9)


@pytest.mark.slow(seconds=15)
def test_the_warm_start_learns_the_teachers_decisions(one_torch_thread):
    trainer = _trainer({"iterations": 6, "teacher": "greedy", "steps": 6, "minibatch": 8})
    nll = [trainer.iteration()["imitation/nll_per_poi"] for _ in range(6)]
    # uniform over the candidates is ~6.4 nats per POI over the four fields; the teacher is learned
    assert nll[-1] < 0.6 * nll[0], nll
    # and the greedy decode agrees with the teacher on a buffered context more often than at the start
    fresh = _trainer({"iterations": 6, "teacher": "greedy"})
    imitation = trainer.imitation
    key = ("train", trainer.seed, imitation.indices[0])
    context = trainer.scenario.context(*key)
    want = {f: v[0] for f, v in imitation.choices.items()}

    def agreement(t: PPOTrainer) -> float:
        plan = t.policy.choices(t.policy(ContextBatch.from_contexts(t.scenario, [context]), greedy=True).actions)[0]
        return float(np.mean([np.mean(plan[f] == want[f]) for f in want]))

    with torch.no_grad():
        assert agreement(trainer) > agreement(fresh) + 0.2


@pytest.mark.slow(seconds=11)
def test_a_resumed_warm_start_goes_on_as_an_uninterrupted_one(one_torch_thread):
    imitation = {"iterations": 3, "teacher": "local_search", "budget": 20, "steps": 2, "minibatch": 4}
    whole = _trainer(imitation)
    want = [_untimed(whole.iteration()) for _ in range(5)]  # 3 warm-start iterations, then PPO
    first = _trainer(imitation)
    got = [_untimed(first.iteration()) for _ in range(2)]
    buffer = io.BytesIO()
    torch.save(first.state_dict(), buffer)
    buffer.seek(0)
    second = _trainer(imitation, seed=3)
    second.load_state_dict(torch.load(buffer, weights_only=True))
    got += [_untimed(second.iteration()) for _ in range(3)]
    assert got == want


def test_the_teacher_cache_gives_the_same_run_without_asking_the_teacher_again(tmp_path, one_torch_thread,
                                                                                 monkeypatch):
    imitation = {"iterations": 2, "teacher": "local_search", "budget": 20, "steps": 1, "minibatch": 4}
    plain = _trainer(imitation)
    want = [_untimed(plain.iteration()) for _ in range(2)]
    cached = {**imitation, "cache": str(tmp_path / "teacher")}
    first = _trainer(cached)
    assert [_untimed(first.iteration()) for _ in range(2)] == want
    assert len(list((tmp_path / "teacher").glob("teacher-*.npz"))) == 2  # one file per iteration's contexts

    def no_search(*args, **kwargs):
        raise AssertionError("the teacher was asked again")

    monkeypatch.setattr(imitation_module, "teach", no_search)
    second = _trainer(cached)
    assert [_untimed(second.iteration()) for _ in range(2)] == want
    # another seed's contexts are not in the cache: it asks the teacher
    with pytest.raises(AssertionError, match="asked again"):
        _trainer(cached, seed=4).iteration()


def test_a_dotted_override_sets_one_entry_of_a_block_and_keeps_the_rest():
    plugins = default_plugins()
    params = {"iterations": 10, "imitation": {"iterations": 4, "budget": 50}}
    _, config = resolve_trainer("ppo", params, {"imitation.cache": "here", "lr": 1e-3}, plugins)
    assert (config.imitation.iterations, config.imitation.budget, config.imitation.cache) == (4, 50, "here")
    assert (config.iterations, config.lr) == (10, 1e-3)
    assert params == {"iterations": 10, "imitation": {"iterations": 4, "budget": 50}}  # the hierarchy's own
    _, config = resolve_trainer("ppo", {}, {"imitation.iterations": 2}, plugins)
    assert (config.imitation.iterations, config.imitation.budget) == (2, 500)  # the block's defaults for the rest
    with pytest.raises(ConfigError, match="'lr' is not a block"):
        resolve_trainer("ppo", {"lr": 1e-3}, {"lr.x": 1}, plugins)
    # a block given as a mapping (a sweep file's trainer:) merges too, where it once replaced the whole block
    # and so switched the hierarchy's warm start off
    _, config = resolve_trainer("ppo", params, {"imitation": {"cache": "here", "budget": 60}}, plugins)
    assert (config.imitation.iterations, config.imitation.budget, config.imitation.cache) == (4, 60, "here")
    _, config = resolve_trainer("ppo", params, {"imitation": {"iterations": 0}}, plugins)
    assert (config.imitation.iterations, config.imitation.budget) == (0, 50)


def test_from_polish_from_on_the_teacher_searches_from_the_policys_best_plan_and_never_below_it(
        tmp_path, one_torch_thread, monkeypatch):
    asked = []

    def recording(scenario, jobs, prune=False):
        plans = teach(scenario, jobs, prune)
        asked.append(list(zip(jobs, plans)))
        return plans

    monkeypatch.setattr(imitation_module, "teach", recording)
    trainer = _trainer({"iterations": 2, "teacher": "local_search", "budget": 20, "steps": 1, "minibatch": 4,
                        "polish_from": 1, "polish_samples": 3, "cache": str(tmp_path / "teacher")})
    first = trainer.iteration()
    assert "imitation/start_score_mean" not in first and all(job[4] is None for job, _ in asked[0])
    import aehrl_surveillance.local_search as baselines

    monkeypatch.setattr(baselines, "starts", lambda *a, **k: (_ for _ in ()).throw(AssertionError("structured")))
    second = trainer.iteration()  # searched from the policy's plans alone: the structured starts are never asked
    scenario = trainer.scenario
    starts = []
    for (key, _, _, _, start), plan in asked[1]:
        compiled = scenario.compile(scenario.context(*key))
        starts.append(scenario.expected(compiled, start).score)
        assert scenario.expected(compiled, plan).score >= starts[-1] - 1e-9  # annealing keeps the best seen
    assert second["imitation/start_score_mean"] == pytest.approx(np.mean(starts), abs=1e-9)
    # the policy's plans are not the scenario's and seed's alone: the polished iteration is not cached
    assert len(list((tmp_path / "teacher").glob("teacher-*.npz"))) == 1


def test_the_scenarios_improver_without_its_own_starts_anneals_from_the_given_plan_alone(monkeypatch):
    import aehrl_surveillance.local_search as baselines
    from aehrl_surveillance.greedy import greedy

    scenario = ae.load_scenario("setting_a")
    context = scenario.context("evaluation", 0, 0)
    compiled = scenario.compile(context)
    start = scenario.check(greedy(scenario, context), context).choice
    monkeypatch.setattr(baselines, "starts", lambda *a, **k: (_ for _ in ()).throw(AssertionError("structured")))
    got = scenario.improve(context, [start], seed=1, budget=60)
    assert scenario.expected(compiled, got).score >= scenario.expected(compiled, start).score
    with pytest.raises(AssertionError, match="structured"):
        scenario.improve(context, [start], seed=1, budget=60, own_starts=True)
    with pytest.raises(ValueError, match="needs a plan to start from"):
        scenario.improve(context, [], seed=1, budget=60)


def test_pruning_sets_to_the_token_each_decision_that_earns_nothing_and_leaves_the_rest():
    from types import SimpleNamespace

    from aehrl_core.domain.fields import DecisionField
    from aehrl_core.domain.scenario import Expected
    from aehrl_core.train.imitation import pruned

    # an additive toy score: task t with nav value v earns worth[t][v]; the token (0) earns 0
    worth = {0: {2: -1.0}, 1: {1: 3.0}, 2: {1: 0.0}, 3: {}}
    calls = []

    def expected(compiled, choice):
        calls.append(1)
        return Expected(sum(worth[t].get(int(v), 0.0) for t, v in enumerate(choice["nav"])), 0.0)

    fields = (DecisionField("robot", "robots"), DecisionField("nav", "humans", "auto"))
    toy = SimpleNamespace(decision_fields=fields, expected=expected)
    choice = {"robot": np.array([1, 0, 1, 0]), "nav": np.array([2, 1, 1, 0])}
    out = pruned(toy, None, choice)
    assert out["nav"].tolist() == [0, 1, 0, 0]  # the harmful one and the tie go; the earning one stays
    assert out["robot"].tolist() == [1, 0, 1, 0]  # a field without a token is not touched
    assert choice["nav"].tolist() == [2, 1, 1, 0]  # the input is not changed
    assert len(calls) == 1 + 3  # the plan, then one simulation per entity-valued token decision


def test_a_pruned_teacher_scores_no_lower_and_is_cached_apart(tmp_path, one_torch_thread):
    scenario = ae.load_scenario("setting_a")
    keys = [("train", 0, n) for n in range(3)]
    jobs = [(k, "local_search", 40, 7, None) for k in keys]
    for key, plain, cut in zip(keys, teach(scenario, jobs), teach(scenario, jobs, prune=True)):
        compiled = scenario.compile(scenario.context(*key))
        assert scenario.expected(compiled, cut).score >= scenario.expected(compiled, plain).score
        assert all(np.all((cut[f] == 0) | (cut[f] == plain[f])) for f in ("nav", "capture", "detect"))
        assert cut["robot"].tolist() == plain["robot"].tolist()
    imitation = {"iterations": 1, "teacher": "local_search", "budget": 20, "steps": 1, "minibatch": 4,
                 "cache": str(tmp_path)}
    _trainer(imitation).iteration()
    _trainer({**imitation, "prune": True}).iteration()
    assert len(list(tmp_path.glob("teacher-*.npz"))) == 2
