"""The plugin contract: registries, duplicates, the block list, installed plugins, docs."""

from __future__ import annotations

import inspect
import json
import shutil
import subprocess
import sys

import pytest

from aehrl_core import hookimpl, hookspecs
from aehrl_core.errors import RegistryError
from aehrl_core.plugins import KINDS, Plugins, Registry, build_plugin_manager
from helpers import ROOT, assert_one_line_error, run_process

HOOKS = [name for name, _ in inspect.getmembers(hookspecs, inspect.isfunction) if name.startswith("aehrl_")]


def test_every_hook_has_a_registry_kind_and_docs():
    assert sorted(KINDS.values()) == sorted(HOOKS)
    docs = (ROOT / "docs" / "hooks.md").read_text()
    for name in HOOKS:
        assert f"`{name}`" in docs, f"{name} is not documented in docs/hooks.md"


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_each_hook_is_called_through_the_plugin_manager(kind):
    class Extra:
        pass

    def impl(registry):
        registry.add(f"test-{kind}", object())

    setattr(Extra, KINDS[kind], staticmethod(hookimpl(impl)))
    extra = Extra()
    plugins = Plugins(build_plugin_manager(extra=(extra,)))
    reg = plugins.registry(kind)
    assert f"test-{kind}" in reg.names()
    assert reg.owner(f"test-{kind}") == plugins.pm.get_name(extra)


def test_built_in_and_surveillance_parts_are_registered():
    plugins = Plugins(build_plugin_manager())
    assert {"uav", "ugv"} <= set(plugins.robot_types.names())
    assert plugins.scenarios.owner("surveillance") == "surveillance"
    assert "random" in plugins.baselines.names()
    assert plugins.human_models.get("paper")
    assert plugins.route_planners.get("nearest_neighbour")


def test_duplicate_key_names_both_plugins():
    class Clash:
        @staticmethod
        @hookimpl
        def aehrl_register_robot_types(registry):
            registry.add("uav", object())

    pm = build_plugin_manager()
    pm.register(Clash(), name="clash")
    with pytest.raises(RegistryError, match="'uav' is registered twice: by plugin 'surveillance' and by plugin 'clash'"):
        Plugins(pm).robot_types


def test_unknown_key_suggests_the_nearest():
    reg: Registry[int] = Registry("encoders")
    reg.add("hca", 1)
    reg.add("cross_attention", 2)
    with pytest.raises(RegistryError, match="unknown encoder 'hcaa'; did you mean 'hca'"):
        reg.get("hcaa")


def test_block_list_disables_a_plugin(monkeypatch):
    monkeypatch.setenv("AEHRL_DISABLED_PLUGINS", "surveillance, aehrl_core.builtin.baselines")
    plugins = Plugins(build_plugin_manager())
    assert "uav" not in plugins.robot_types.names()
    assert "random" not in plugins.baselines.names()


@pytest.fixture(scope="module")
def quadruped_site(tmp_path_factory):
    """The example plugin pip-installed into a private folder (the venv stays untouched)."""
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("quadruped") / "quadruped"  # a copy: the build writes into its source folder
    shutil.copytree(ROOT / "plugins" / "quadruped", source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                    "--target", str(target), str(source)], check=True, capture_output=True, timeout=300)
    return target


@pytest.mark.slow(seconds=13)  # pip install + six CLI subprocesses
def test_installed_plugin_appears_and_is_usable(quadruped_site, tmp_path):
    env = {"PYTHONPATH": str(quadruped_site)}
    listing = run_process("plugins", env=env)
    assert listing.returncode == 0, listing.stderr
    assert "quadruped  (aehrl-quadruped 0.2.0)" in listing.stdout
    assert "robot_types     quadruped" in listing.stdout
    scenario = quadruped_site / "aehrl_quadruped" / "mixed_team.yaml"
    assert run_process("validate", scenario, env=env).returncode == 0
    out = tmp_path / "ctx"
    assert run_process("generate", scenario, "--seed", "3", "--count", "4", "--out", out, env=env).returncode == 0
    types = {r["type"] for f in out.glob("*.json") for r in json.loads(f.read_text())["robots"]}
    assert "quadruped" in types
    ctx = next(f for f in sorted(out.glob("*.json")) if "quadruped" in f.read_text())
    plan = tmp_path / "plan.json"
    assert run_process("baseline", "random", ctx, "--out", plan, env=env).returncode == 0
    sim = run_process("simulate", ctx, plan, "--json", env=env)
    assert sim.returncode == 0 and json.loads(sim.stdout)["makespan"] > 0
    # without the plugin the same files are rejected with a pointed error
    assert_one_line_error(run_process("validate", scenario), "robot_types[2]", "unknown robot type 'quadruped'")
    assert_one_line_error(run_process("simulate", ctx, plan), ".type", "unknown robot type 'quadruped'")


def _broken_plugin(site) -> None:
    """An installed distribution ``aehrl-broken-ep 0.1`` whose ``aehrl`` entry point fails to import."""
    info = site / "aehrl_broken_ep-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: aehrl-broken-ep\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[aehrl]\nbroken = aehrl_broken_ep\n")
    (site / "aehrl_broken_ep.py").write_text("import no_such_module_xyz  # a dependency that is not installed\n")


def test_plugin_whose_entry_point_fails_to_import_is_named_in_one_line(tmp_path, monkeypatch):
    _broken_plugin(tmp_path)
    env = {"PYTHONPATH": str(tmp_path)}
    assert_one_line_error(run_process("plugins", env=env), "aehrl plugins:", "plugin 'broken'", "aehrl-broken-ep 0.1",
                          "No module named 'no_such_module_xyz'", "AEHRL_DISABLED_PLUGINS=broken")
    # the API raises the typed error; the block list the message names does switch it off
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(RegistryError, match="plugin 'broken'.*failed to import"):
        build_plugin_manager()
    monkeypatch.setenv("AEHRL_DISABLED_PLUGINS", "broken")
    assert "uav" in Plugins(build_plugin_manager()).robot_types.names()
