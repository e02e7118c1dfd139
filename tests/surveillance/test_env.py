"""The surveillance gymnasium environments (docs/model.md §6): one episode builds one plan."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aehrl_core as ae
from aehrl_core.plugins import default_plugins
from aehrl_surveillance.env import HierarchicalSurveillanceEnv, SurveillanceEnv, sample_masked

FLAT = "aehrl/Surveillance-v0"
HIER = "aehrl/SurveillanceHierarchical-v0"
FIELDS = ("robot", "nav", "capture", "detect")


@pytest.fixture(scope="module")
def scenario():
    return ae.load_scenario("setting_a")


def make(env_id: str, **kwargs):
    default_plugins().register_envs()
    return gymnasium.make(env_id, scenario="setting_a", **kwargs)


def run_episode(env, seed: int, actions_rng: np.random.Generator):
    """Reset with ``seed`` and play uniform masked actions; returns (rewards, terminations, last info)."""
    obs, info = env.reset(seed=seed)
    rewards, terms = [], []
    terminated = False
    while not terminated:
        action = sample_masked(info["action_mask"], actions_rng)
        obs, reward, terminated, truncated, info = env.step(action)
        assert not truncated
        rewards.append(reward)
        terms.append(terminated)
    return obs, rewards, terms, info


@pytest.mark.parametrize("env_id", [FLAT, HIER])
def test_check_env_through_the_plugin_registration(env_id):
    assert env_id in default_plugins().register_envs()
    env = make(env_id).unwrapped
    # gymnasium's passive checks only warn (e.g. an observation outside its space): make them fail
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    for seed in range(3):  # and say it directly, for every observation of whole episodes
        obs, info = env.reset(seed=seed)
        assert obs in env.observation_space
        terminated = False
        while not terminated:
            obs, _, terminated, _, info = env.step(sample_masked(info["action_mask"], np.random.default_rng(seed)))
            assert obs in env.observation_space, (seed, {k: v for k, v in obs.items() if k != "tasks"})


def test_spaces_are_fixed_by_the_team_sizes(scenario):
    env = make(HIER).unwrapped
    k, i, j = 5, 7, 50
    dims = scenario.feature_dims()
    obs_space = env.observation_space
    assert obs_space["humans"].shape == (k, dims["humans"]) and obs_space["humans"].dtype == np.float32
    assert obs_space["robots"].shape == (i, dims["robots"])
    assert obs_space["tasks"].shape == (j, dims["tasks"])
    assert obs_space["option"].n == 4
    # decisions are value + 1 (0 = not decided): robot has i candidates, the others a token + k humans
    assert obs_space["decisions"].nvec.shape == (4, j)
    assert obs_space["decisions"].nvec[:, 0].tolist() == [i + 1, k + 2, k + 2, k + 2]
    assert env.action_space.nvec[:, 0].tolist() == [i, k + 1, k + 1, k + 1]
    obs, info = env.reset(seed=0)
    assert obs in obs_space
    assert info["action_mask"].shape == (4, j, i) and info["action_mask"].dtype == bool


def test_same_seed_same_context_and_reward():
    env_a, env_b = make(HIER).unwrapped, make(HIER).unwrapped
    _, rew_a, _, info_a = run_episode(env_a, 7, np.random.default_rng(3))
    _, rew_b, _, info_b = run_episode(env_b, 7, np.random.default_rng(3))
    assert env_a.context == env_b.context and env_a.context_index == env_b.context_index
    assert rew_a == rew_b and info_a["plan"] == info_b["plan"]
    env_a.reset(seed=8)
    assert env_a.context != env_b.context


def test_context_comes_from_the_split_stream(scenario):
    env = make(HIER, split="validation", seed_stream=4).unwrapped
    _, info = env.reset(seed=1)
    assert env.context == scenario.context("validation", 4, info["context_index"])
    env.reset(options={"index": 12})
    assert env.context == scenario.context("validation", 4, 12)


def test_hierarchical_episode_lasts_one_step_per_option_with_reward_at_the_end(scenario):
    env = make(HIER).unwrapped
    obs, rewards, terms, info = run_episode(env, 0, np.random.default_rng(0))
    assert len(rewards) == 4 and rewards[:3] == [0.0, 0.0, 0.0] and terms == [False, False, False, True]
    assert rewards[-1] == pytest.approx(info["normalised"])
    assert (obs["decisions"] > 0).all()


def test_lower_option_sees_decisions_so_far_and_its_own_mask():
    env = make(HIER, options=[["robot"], ["nav", "capture"], ["detect"]]).unwrapped
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    assert obs["option"] == 0 and info["active_fields"].tolist() == [True, False, False, False]
    assert (obs["decisions"] == 0).all()
    first = sample_masked(info["action_mask"], rng)
    obs, reward, terminated, _, info = env.step(first)
    assert obs["option"] == 1 and not terminated and reward == 0.0
    assert (obs["decisions"][0] == first[0] + 1).all() and (obs["decisions"][1:] == 0).all()
    assert info["option_fields"] == ("nav", "capture")
    assert info["active_fields"].tolist() == [False, True, True, False]
    mask = info["action_mask"]
    assert mask[1, :, :6].all() and not mask[1, :, 6:].any()  # auto + 5 humans
    assert mask[0, :, 0].all() and not mask[0, :, 1:].any()  # inactive row: placeholder 0 only


@pytest.mark.parametrize("env_id", [FLAT, HIER])
def test_random_masked_plan_scores_as_the_simulator_says(env_id, scenario):
    env = make(env_id, reward="expected").unwrapped
    for seed in range(3):
        _, rewards, _, info = run_episode(env, seed, np.random.default_rng(seed))
        result = ae.simulate(env.context, info["plan"], scenario=scenario)
        assert rewards[-1] == pytest.approx(result.expected, abs=1e-9)
        assert info["expected"] == pytest.approx(result.expected, abs=1e-9)
        assert info["normalised"] == pytest.approx(result.normalised, abs=1e-12)
        assert info["makespan"] == pytest.approx(result.makespan, abs=1e-9)
        _, indexed = ae.load_plan(info["plan"], env.context, scenario=scenario)
        for name in FIELDS:
            assert (indexed.choice[name] == info["choice"][name]).all()


def test_flat_env_is_one_step():
    env = make(FLAT).unwrapped
    assert env.options == (FIELDS,)
    _, rewards, terms, info = run_episode(env, 5, np.random.default_rng(5))
    assert terms == [True] and -1.0 <= rewards[0] <= 1.0
    assert rewards[0] == pytest.approx(info["normalised"])


def test_sampled_reward_is_seeded_by_the_env(scenario):
    env = make(FLAT, reward="sampled").unwrapped
    _, rew_a, _, info_a = run_episode(env, 2, np.random.default_rng(0))
    _, rew_b, _, info_b = run_episode(env, 2, np.random.default_rng(0))
    assert rew_a == rew_b and info_a["sample_seed"] == info_b["sample_seed"]
    again = ae.simulate(env.context, info_a["plan"], scenario=scenario, seed=info_a["sample_seed"])
    assert rew_a[-1] == again.sampled == info_a["sampled"]


@pytest.mark.parametrize("options, message", [
    ([["robot"], ["nav"], ["capture"]], "detect"),
    ([["robot", "nav"], ["nav", "capture"], ["detect"]], "twice"),
    ([["robot", "robot"], ["nav", "capture", "detect"]], "twice"),
    ([["robot"], ["navv", "capture", "detect"]], "did you mean 'nav'"),
    ([["robot"], [], ["nav", "capture", "detect"]], "empty"),
    (["robot", "nav", "capture", "detect"], "list of field names"),
])
def test_bad_options_are_rejected(options, message):
    with pytest.raises(ValueError, match=message):
        HierarchicalSurveillanceEnv(scenario="setting_a", options=options)


def test_bad_arguments_are_rejected():
    for kwargs in ({"reward": "score"}, {"split": "test"}, {"fidelity": "fast"}, {"seed_stream": -1}):
        with pytest.raises(ValueError):
            SurveillanceEnv(scenario="setting_a", **kwargs)


def test_a_setting_that_draws_its_team_sizes_is_refused():
    with pytest.raises(ValueError, match="setting_mix draws its team sizes per context"):
        SurveillanceEnv(scenario="setting_mix")


def test_invalid_actions_raise():
    env = make(HIER).unwrapped
    _, info = env.reset(seed=0)
    good = sample_masked(info["action_mask"], np.random.default_rng(0))
    env.step(good)  # robot done; now nav
    bad = np.zeros((4, 50), dtype=np.int64)
    bad[1, 3] = 6  # nav takes auto + 5 humans = 0..5
    with pytest.raises(ValueError, match="nav"):
        env.step(bad)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((1, 50), dtype=np.int64))
    with pytest.raises(ValueError, match="integers"):
        env.step(np.zeros((4, 50)))
    with pytest.raises(ValueError):
        env.step(np.full((4, 50), -1))
    for _ in range(3):
        env.step(np.zeros((4, 50), dtype=np.int64))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((4, 50), dtype=np.int64))


def test_reset_can_pin_a_given_context(scenario):
    env = make(HIER).unwrapped
    context = scenario.context("evaluation", 0, 5)
    env.reset(options={"context": context})
    assert env.context == context
    other = ae.load_scenario("setting_b").context("evaluation", 0, 0)
    with pytest.raises(ValueError, match="team sizes"):
        env.reset(options={"context": other})
    with pytest.raises(ValueError, match="index"):
        env.reset(options={"idx": 3})


def test_n_contexts_bounds_the_training_pool():
    env = make(FLAT, n_contexts=3).unwrapped
    seen = {env.reset(seed=s)[1]["context_index"] for s in range(30)}
    assert seen == {0, 1, 2}
