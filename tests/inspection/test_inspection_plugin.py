"""The example scenario plugin (plugins/inspection), installed from its built wheel as a user installs it.

The mission's rules by hand on a two-pylon context, its contract and its bound, and the commands of the tutorial
(docs/plugins.md) in order, on a tiny budget: validate, generate, baseline, simulate, train, evaluate, compare.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile

import pytest

import aehrl_core as ae
from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import OutcomeHook, PlanStateHook, Scenario, UpperBoundHook
from aehrl_core.plugins import default_plugins
from helpers import ROOT, TINY, assert_one_line_error, run_process

PLUGIN = ROOT / "plugins" / "inspection"
SCENARIO = "aehrl_inspection/pylons.yaml"
HIERARCHY = "aehrl_inspection/inspect2.yaml"


@pytest.fixture(scope="module")
def inspection_wheel(tmp_path_factory):
    """The plugin's wheel, built from a copy (the build writes into its source folder) and pip-installed into a
    private folder: ``(wheel, site)``; the venv stays untouched."""
    root = tmp_path_factory.mktemp("inspection")
    source = root / "src"
    shutil.copytree(PLUGIN, source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    subprocess.run([*pip, "wheel", "--quiet", "--no-deps", "--no-build-isolation", "--wheel-dir", str(root / "dist"),
                    str(source)], check=True, capture_output=True, timeout=300)
    (wheel,) = (root / "dist").glob("aehrl_inspection-*.whl")
    subprocess.run([*pip, "install", "--quiet", "--no-deps", "--target", str(root / "site"), str(wheel)],
                   check=True, capture_output=True, timeout=300)
    return wheel, root / "site"


@pytest.fixture
def pylons(inspection_wheel, monkeypatch):
    """The installed plugin in this process too (its ``.dist-info`` on ``sys.path``): the pylons scenario."""
    monkeypatch.syspath_prepend(str(inspection_wheel[1]))
    default_plugins.cache_clear()
    yield ae.load_scenario(inspection_wheel[1] / SCENARIO)
    monkeypatch.undo()
    default_plugins.cache_clear()


def test_the_wheel_carries_the_entry_point_and_the_mission_files(inspection_wheel):
    names = set(zipfile.ZipFile(inspection_wheel[0]).namelist())
    assert {SCENARIO, HIERARCHY, "aehrl_inspection/plugin.py"} <= names
    (entry_points,) = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
    text = zipfile.ZipFile(inspection_wheel[0]).read(entry_points).decode()
    assert "[aehrl]" in text and "inspection = aehrl_inspection.plugin" in text


def _two_pylons(scenario: Scenario, **changes) -> tuple[Scenario, Context]:
    """One quadcopter (12 m/s, films 30 s), one inspector (high skill: 0.80 on hard; medium pace: hard takes 180 s),
    the base at (0, 0), P1 (easy) 600 m east, P2 (hard) 800 m north of P1: 1,000 m from the base."""
    config = scenario.Config.model_validate({**scenario.config.model_dump(), "drone_types": ["quadcopter"],
                                             **changes})
    context = Context.model_validate({
        "area": (1000.0, 1000.0), "base": (0.0, 0.0),
        "humans": [{"id": "I1", "cognitive": 0.4, "skill": 0.7}], "robots": [{"id": "D1", "type": "quadcopter"}],
        "tasks": [{"id": "P1", "x": 600.0, "y": 0.0, "difficulty": "easy"},
                  {"id": "P2", "x": 600.0, "y": 800.0, "difficulty": "hard"}]})
    return type(scenario).from_config(config, scenario.plugins), context


def _plan(scenario: Scenario, context: Context, detect: list[int]):
    return scenario.plan_from_indices(context, {"robot": [0, 0], "detect": detect})


def test_a_drone_films_in_route_order_and_an_inspector_reviews_by_the_report_time(pylons):
    scenario, context = _two_pylons(pylons)
    result = scenario.simulate(context, _plan(scenario, context, [0, 1]))  # P1 onboard, P2 by I1
    p1, p2 = result.tasks["P1"], result.tasks["P2"]
    assert (p1.arrive, p1.capture_end, p1.end, p1.p) == (50.0, 80.0, 80.0, 0.85)  # 600 m at 12 m/s, 30 s filming
    assert p2.arrive == pytest.approx(80 + 800 / 12) and p2.start == p2.capture_end == pytest.approx(p2.arrive + 30)
    assert p2.end == pytest.approx(p2.start + 180) and p2.p == 0.80 and p2.detect == "I1"
    assert result.expected == pytest.approx(1 * 0.85 + 3 * 0.80) and result.makespan == pytest.approx(p2.end)
    assert result.robots["D1"] == pytest.approx(p2.capture_end + 1000 / 12)  # home from P2
    assert [(iv.task, iv.activity) for iv in result.humans["I1"]] == [("P2", "classify")]

    late = _two_pylons(pylons, report_s=300.0)[0].simulate(context, _plan(scenario, context, [0, 1]))
    assert not late.tasks["P2"].scored and late.expected == pytest.approx(0.85)  # P2's review ends at 356.7 s


def test_a_drone_flies_home_before_a_leg_its_battery_could_not_bring_it_back_from(pylons):
    scenario, context = _two_pylons(pylons, range_m={"quadcopter": 2000.0, "fixed_wing": 20000.0})
    result = scenario.simulate(context, _plan(scenario, context, [1, 1]))  # 600 + 800 + 1000 m > 2000 m
    assert list(result.tasks) == ["P1"] and result.robots["D1"] == pytest.approx(80 + 600 / 12)
    assert result.expected == pytest.approx(1 * 0.97)  # P1 by the high-skill inspector; P2 not reached
    assert scenario.expected(scenario.compile(context), {"robot": [0, 0], "detect": [1, 1]}) == (
        pytest.approx(result.expected), pytest.approx(result.makespan))


def test_the_scenario_meets_the_contract_and_its_bound_holds(pylons):
    assert isinstance(pylons, Scenario) and isinstance(pylons, UpperBoundHook)
    assert not isinstance(pylons, PlanStateHook) and not isinstance(pylons, OutcomeHook)
    assert pylons.context("train", 3, 7) == pylons.context("train", 3, 7) != pylons.context("train", 3, 8)
    for context in pylons.contexts("evaluation", 0, 5):
        Context.model_validate(context.model_dump(), context={"robot_types": pylons.plugins.robot_types.names()})
        bound = pylons.upper_bound(context)
        heuristic = ae.simulate(context, ae.baseline("sectors", context, scenario=pylons), scenario=pylons).expected
        random = ae.simulate(context, ae.baseline("random", context, scenario=pylons), scenario=pylons).expected
        assert random < heuristic <= bound <= sum(p for p in pylons.compile(context).points)


@pytest.mark.slow(seconds=35)  # the wheel, nine CLI processes, one of them a training, one an evaluation
def test_the_tutorials_commands_run_from_the_installed_wheel(inspection_wheel, mlflow_store, tmp_path):
    site = inspection_wheel[1]
    env = {"PYTHONPATH": str(site)}
    scenario, hierarchy = site / SCENARIO, site / HIERARCHY
    mlflow_store(tmp_path)  # the default store, ./mlflow.db, already migrated

    def aehrl(*args) -> subprocess.CompletedProcess:
        done = run_process(*args, cwd=tmp_path, env=env)
        assert done.returncode == 0, (args, done.stdout, done.stderr)
        return done

    listing = aehrl("plugins").stdout
    assert "inspection  (aehrl-inspection 0.1.0)" in listing and "scenarios       inspection" in listing
    assert "robot_types     quadcopter, fixed_wing" in listing and "baselines       sectors" in listing
    assert aehrl("validate", scenario, hierarchy).stdout.count("ok  ") == 2
    typo = tmp_path / "typo.yaml"
    typo.write_text(scenario.read_text().replace("drones: 4", "drone: 4"))
    assert_one_line_error(run_process("validate", typo, env=env), "typo.yaml:", "drone: unknown key",
                          "did you mean 'drones'?")

    aehrl("generate", scenario, "--seed", "0", "--count", "3", "--out", "ctx")
    aehrl("baseline", "sectors", "ctx/000.context.json", "--scenario", scenario, "--out", "plan.json")
    simulated = json.loads(aehrl("simulate", "ctx/000.context.json", "plan.json", "--scenario", scenario,
                                 "--json").stdout)
    assert 0 < simulated["expected"] <= simulated["upper_bound"]

    overrides = [a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]
    trained = aehrl("train", hierarchy, "--scenario", scenario, "--iterations", "2", "--quiet", *overrides)
    assert "runs/inspect2-pylons-s0" in trained.stdout
    aehrl("evaluate", "runs/inspect2-pylons-s0", "random", "sectors", "--scenario", scenario, "--episodes", "3",
          "--quiet")
    (report,) = (tmp_path / "evaluations").glob("pylons-seed0-n3.json")
    assert [c["label"] for c in json.loads(report.read_text())["contenders"]] == ["Inspect2", "RA", "sectors"]
    aehrl("compare", report, "--out", "report")
    table = (tmp_path / "report" / "comparison.md").read_text()
    assert all(f"| {label} |" in table for label in ("Inspect2", "RA", "sectors"))
