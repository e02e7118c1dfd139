"""Shipped planners: the surveillance plugin's ``wp1`` plans every setting by name, from Python and the command
line, says how it was made, and a name resolves as docs/hooks.md ("Shipped planners") says."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
import torch
import yaml

import aehrl_core as ae
from aehrl_core import hookimpl
from aehrl_core.planning.assign import load_policy
from aehrl_core.errors import CheckpointError, ConfigError, RegistryError
from aehrl_core.evaluate.contenders import resolve_contenders
from aehrl_core.planning.planners import (FILES, PROVENANCE, Provenance, Score, describe, load_provenance, planner,
                                 planner_folder, score_from_report, ship)
from aehrl_core.plugins import Plugins, build_plugin_manager, default_plugins
from aehrl_core.train import checkpoint as ck
from helpers import assert_one_line_error, run_cli, run_process

SETTINGS = ("setting_a", "setting_b", "setting_c")


@pytest.fixture(scope="module")
def shipped() -> Path:
    return planner(default_plugins().planners, "wp1").folder


def _plugin(**planners: Path) -> object:
    """A plugin object registering ``planners`` (name -> folder) through the hook."""

    class Extra:
        @staticmethod
        @hookimpl
        def aehrl_register_planners(registry):
            for name, folder in planners.items():
                registry.add(name, folder)

    return Extra()


def _copy(shipped: Path, to: Path, *, model: str | None = None) -> Path:
    """A copy of the shipped planner's folder; ``model`` renames the model in its ``model.yaml``."""
    shutil.copytree(shipped, to)
    if model is not None:
        meta = ck.load_meta(to)
        ck.save_meta({**meta, "model": model}, to / ck.META)
    return to


def test_the_surveillance_plugin_ships_wp1_with_its_files_and_provenance(shipped):
    plugins = default_plugins()
    assert plugins.planners.owner("wp1") == "surveillance"
    assert shipped.is_relative_to(Path(__import__("aehrl_surveillance").__file__).parent)
    assert sorted(p.name for p in shipped.iterdir() if p.is_file()) == sorted(FILES)
    prov = load_provenance(shipped)
    meta = ck.load_meta(shipped)
    assert prov.command.startswith("aehrl train wp1") and meta["model"] == "WP1" and meta["seed"] == prov.seed
    assert prov.trained.iterations >= 1 and prov.trained.seconds > 0


def test_the_shipped_weights_load_weights_only(shipped):
    weights = torch.load(shipped / ck.WEIGHTS, map_location="cpu", weights_only=True)
    assert weights and all(isinstance(v, torch.Tensor) for v in weights.values())
    policy = load_policy("wp1")  # its network must take every tensor, shape for shape (check_fits)
    assert policy.name == "WP1" and Path(policy.source) == shipped
    assert set(policy.policy.state_dict()) == set(weights)


@pytest.mark.parametrize("setting", SETTINGS)
def test_the_shipped_planner_plans_a_context_of_each_setting(setting):
    """A change to the network that the shipped weights no longer fit fails here, for every team size."""
    scenario = ae.load_scenario(setting)
    context = scenario.context("evaluation", 0, 0)
    plan = load_policy("wp1").assign(context)
    result = scenario.simulate(context, plan)
    greedy = scenario.simulate(context, scenario.plugins.baselines.get("greedy")(scenario, context, seed=0,
                                                                                 budget=None))
    assert len(plan.assignments) == len(context.tasks) and result.expected > 0.5 * greedy.expected


def test_plugins_names_the_shipped_planner_with_its_provenance(shipped):
    prov = load_provenance(shipped)
    listing = run_cli("plugins")
    assert listing.returncode == 0, listing.stderr
    lines = listing.stdout.splitlines()
    assert "    planners        wp1" in lines
    (line,) = [x for x in lines if x.strip().startswith("wp1:")]
    setting = ck.load_meta(shipped)["setting"]  # the setting of its last training
    for fragment in (f"WP1 trained on {setting}", f"`{prov.command}`", f"seed {prov.seed}", prov.commit[:10],
                     prov.trained.machine, "APS / greedy's:"):
        assert fragment in line, (fragment, line)


def test_assign_wp1_from_the_command_line(tmp_path):
    assert run_cli("generate", "setting_b", "--seed", "0", "--count", "1", "--out", tmp_path, "--quiet"
                   ).returncode == 0
    context = tmp_path / "000.context.json"
    done = run_process("assign", "wp1", context, "--out", tmp_path / "plan.json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote WP1 plan" in done.stdout
    assert ae.simulate(context, tmp_path / "plan.json", scenario="setting_b").expected > 0


def test_a_bad_planner_name_is_one_line_with_the_nearest(tmp_path):
    context = tmp_path / "000.context.json"
    assert run_cli("generate", "setting_a", "--seed", "0", "--count", "1", "--out", tmp_path, "--quiet"
                   ).returncode == 0
    assert_one_line_error(run_cli("assign", "wp2", context, cwd=tmp_path), "aehrl assign:", "'wp2'",
                          "neither a checkpoint directory nor a shipped planner", "did you mean 'wp1'")
    assert_one_line_error(run_cli("evaluate", "wp2+search@20", "--episodes", "2", "--no-tracking", cwd=tmp_path),
                          "aehrl evaluate:", "'wp2+search@20'", "did you mean 'wp1'")
    assert_one_line_error(run_cli("evaluate", "wpl", "--episodes", "2", "--no-tracking", cwd=tmp_path),
                          "unknown planner or baseline 'wpl'", "did you mean 'wp1'", "planners: wp1",
                          "baselines: greedy, local_search, random")
    with pytest.raises(CheckpointError, match="unknown planner 'wp2'; did you mean 'wp1'"):
        load_policy("wp2")
    assert not list(tmp_path.glob("evaluations"))


def test_a_checkpoint_on_disk_named_like_a_planner_wins(shipped, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    registry = default_plugins().planners
    (tmp_path / "wp1").mkdir()  # a folder that is no checkpoint: the name still means the planner
    assert planner_folder("wp1", registry) == shipped and load_policy("wp1").name == "WP1"
    shutil.rmtree(tmp_path / "wp1")
    _copy(shipped, tmp_path / "wp1", model="Mine")
    assert planner_folder("wp1", registry) is None
    assert load_policy("wp1").name == "Mine"
    (contender,) = resolve_contenders(["wp1"], default_plugins())
    assert contender.label == "Mine" and contender.source == "wp1"
    # a path is always a path, even one that ends in a planner's name
    assert planner_folder(tmp_path / "elsewhere" / "wp1", registry) is None
    with pytest.raises(CheckpointError, match="not a checkpoint directory"):
        load_policy(tmp_path / "elsewhere" / "wp1")


def test_evaluate_takes_a_planner_name_as_a_learned_contender_with_its_settings(shipped):
    plain, searched, greedy = resolve_contenders(["wp1", "wp1+search@200", "greedy"], default_plugins())
    # labelled apart from a model of the same name trained here
    assert (plain.kind, plain.label, Path(plain.source)) == ("learned", "WP1-shipped", shipped)
    assert (searched.kind, searched.label, searched.decoding.search, Path(searched.source)) == (
        "learned", "WP1-shipped+search@200", 200, shipped)
    assert (greedy.kind, greedy.source) == ("baseline", "greedy")


def test_the_planner_hook_is_called_through_the_plugin_manager(shipped, tmp_path):
    mine = _copy(shipped, tmp_path / "mine", model="Mine")
    extra = _plugin(mine=mine)
    plugins = Plugins(build_plugin_manager(extra=(extra,)))
    assert plugins.planners.owner("mine") == plugins.pm.get_name(extra)
    assert set(plugins.planners.names()) == {"wp1", "mine"}
    assert planner(plugins.planners, "mine").folder == mine
    assert planner_folder("mine", plugins.planners) == mine
    assert resolve_contenders(["mine"], plugins)[0].label == "Mine-shipped"


def test_a_planner_registered_twice_names_both_plugins(shipped):
    pm = build_plugin_manager()
    pm.register(_plugin(wp1=shipped), name="clash")
    with pytest.raises(RegistryError, match="planners 'wp1' is registered twice: by plugin 'surveillance' and by "
                                            "plugin 'clash'"):
        Plugins(pm).planners


def test_a_planner_folder_without_its_files_names_the_plugin_and_the_file(shipped, tmp_path):
    broken = _copy(shipped, tmp_path / "broken")
    (broken / PROVENANCE).unlink()
    plugins = Plugins(build_plugin_manager(extra=(_plugin(broken=broken, odd=42),)))
    with pytest.raises(CheckpointError, match=r"planner 'broken' of plugin '.*': .*broken has no provenance.yaml"):
        planner_folder("broken", plugins.planners)
    with pytest.raises(CheckpointError, match="a planner is a folder path, got int"):
        planner(plugins.planners, "odd")


def test_bad_provenance_is_one_line_naming_the_file_line_and_key(shipped, tmp_path, monkeypatch):
    bad = _copy(shipped, tmp_path / "bad")
    text = (bad / PROVENANCE).read_text()
    (bad / PROVENANCE).write_text(text + "seeds: [1, 2]\n")
    line = len(text.splitlines()) + 1
    with pytest.raises(ConfigError, match=rf"provenance.yaml:{line}:1 seeds: unknown key; did you mean 'seed'"):
        load_provenance(bad)
    (bad / PROVENANCE).write_text(re.sub(r"(?m)^seed: \d+$", "seed: -1", text))
    at = next(n for n, x in enumerate(text.splitlines(), 1) if x.startswith("seed:"))
    with pytest.raises(ConfigError, match=rf"provenance.yaml:{at}:7 seed: .*greater than or equal to 0"):
        load_provenance(bad)
    (bad / PROVENANCE).write_text(text + "seeds: [1, 2]\n")
    plugins = Plugins(build_plugin_manager(extra=(_plugin(bad=bad),)))
    monkeypatch.setattr("aehrl_core.cli.mission.default_plugins", lambda: plugins)
    assert_one_line_error(run_cli("plugins"), "aehrl plugins:", f"{bad / PROVENANCE}:{line}:1 seeds: unknown key")


def test_ship_writes_a_planner_folder_and_its_scores_read_back(shipped, tmp_path):
    report = {"episodes": 500, "seed": 0, "contenders": [
        {"kind": "learned", "source": str(shipped), "samples": 1, "augment": 1, "search": 0,
         "summary": {"aps": 661.5, "makespan_mean": 4300.0}},
        {"kind": "learned", "source": str(shipped), "samples": 1, "augment": 1, "search": 200,
         "summary": {"aps": 700.0, "makespan_mean": 4200.0}},
        {"kind": "baseline", "source": "greedy", "budget": None, "summary": {"aps": 630.0, "makespan_mean": 4250.0}}]}
    score = score_from_report(report, shipped)
    assert score == Score(episodes=500, seed=0, aps=661.5, greedy_aps=630.0, makespan=4300.0, greedy_makespan=4250.0)
    assert score.ratio == pytest.approx(1.05)
    with pytest.raises(CheckpointError, match="no greedy"):
        score_from_report({**report, "contenders": report["contenders"][:1]}, shipped)

    before = load_provenance(shipped)
    after = Provenance(**{**before.model_dump(), "scores": {"setting_a": score, "setting_c": score}})
    folder = ship(shipped, tmp_path / "planners" / "again", after)
    assert (folder / ck.WEIGHTS).read_bytes() == (shipped / ck.WEIGHTS).read_bytes()
    assert load_provenance(folder) == after
    assert yaml.safe_load((folder / PROVENANCE).read_text())["scores"]["setting_a"]["greedy_aps"] == 630.0
    line = describe(planner(Plugins(build_plugin_manager(extra=(_plugin(again=folder),))).planners, "again"))
    assert line.endswith("APS / greedy's: setting_a 1.050, setting_c 1.050 (500 evaluation contexts)")
