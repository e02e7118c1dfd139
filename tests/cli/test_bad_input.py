"""Every bad-input path: one line naming file:line:col and the key, exit 2, nothing written.

Each case runs twice: through the command line, and through the Python API (a typed exception
with the same message).
"""

from __future__ import annotations

import json
import shutil

import pytest

import aehrl_core as ae
from aehrl_core.errors import ConfigError, PlanError
from helpers import EXAMPLES, ROOT, assert_one_line_error, run_cli

CTX = EXAMPLES / "02-queue-for-one-operator.context.json"
PLAN = EXAMPLES / "02-queue-for-one-operator.plan.json"


def edited(tmp_path, source, name, edit):
    data = json.loads(source.read_text())
    edit(data)
    path = tmp_path / name
    path.write_text(json.dumps(data, indent=1))
    return path


def _set(path, value):
    def edit(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        if value is KeyError:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return edit


CONTEXT_CASES = {
    "skill above pi/4": (("humans", 0, "skill"), 0.9, "humans[0].skill", "(0, pi/4)"),
    "skill zero": (("humans", 1, "skill"), 0.0, "humans[1].skill", "(0, pi/4)"),
    "NaN coordinate": (("tasks", 2, "x"), float("nan"), "tasks[2].x", "finite"),
    "string coordinate": (("tasks", 0, "y"), "400", "tasks[0].y", "valid number"),
    "unknown key": (("tasks", 0, "dificulty"), "easy", "tasks[0].dificulty", "did you mean 'difficulty'"),
    "unknown difficulty": (("tasks", 1, "difficulty"), "extreme", "tasks[1].difficulty", "'easy'"),
    "unknown robot type": (("robots", 0, "type"), "uvg", "robots[0].type", "did you mean 'ugv'"),
    "missing key": (("tasks", 0, "x"), KeyError, "tasks[0].x", "missing"),
    "duplicate id": (("robots", 1, "id"), "R1", "robots[1].id", "duplicate id 'R1'"),
    "reserved id": (("humans", 0, "id"), "auto", "humans[0].id", "reserved"),
    "POIs coincide": (("tasks", 2), {"id": "T3", "x": 1500.0, "y": 1000.0, "difficulty": "easy"}, "tasks[2]",
                      "coincides with task T1"),
    "POI on the base": (("tasks", 1), {"id": "T2", "x": 1000.0, "y": 1000.0, "difficulty": "easy"}, "tasks[1]",
                        "coincides with the base"),
    "outside area": (("tasks", 0, "x"), 2500.0, "tasks[0]", "outside the area"),
}




@pytest.mark.parametrize("case", sorted(CONTEXT_CASES))
def test_bad_context(tmp_path, case):
    loc, value, key, fragment = CONTEXT_CASES[case]
    bad = edited(tmp_path, CTX, "bad.context.json", _set(loc, value))
    proc = run_cli("simulate", bad, PLAN)
    assert_one_line_error(proc, f"{bad}:", f" {key}: ", fragment)
    line = int(proc.stderr.split(f"{bad}:")[1].split(":")[0])
    assert 1 < line < len(bad.read_text().splitlines())
    with pytest.raises(ConfigError) as info:
        ae.simulate(bad, PLAN)
    assert info.value.key == key and fragment in str(info.value) and info.value.line == line


PLAN_CASES = {
    "misses a task": (lambda p: p["assignments"].pop(1), "assignments", "T2"),
    "repeats a task": (lambda p: p["assignments"][2].update(task="T1"), "assignments[2].task", "assigned twice"),
    "invents a task": (lambda p: p["assignments"][0].update(task="T9"), "assignments[0].task", "unknown task 'T9'"),
    "invents a robot": (lambda p: p["assignments"][1].update(robot="R7"), "assignments[1].robot", "unknown robot 'R7'"),
    "invents a human": (lambda p: p["assignments"][1].update(nav="H3"), "assignments[1].nav", "unknown human 'H3'"),
    "onboard as nav": (lambda p: p["assignments"][1].update(nav="onboard"), "assignments[1].nav", "'auto' or"),
    "auto as detect": (lambda p: p["assignments"][0].update(detect="auto"), "assignments[0].detect", "'onboard' or"),
    "unknown key": (lambda p: p["assignments"][0].update(detector="H1"), "assignments[0].detector", "unknown key"),
    "route of the wrong robot": (lambda p: p.update(routes={"R1": ["T2"]}), "routes.R1[0]", "not assigned to robot"),
    "route misses a task": (lambda p: p.update(routes={"R2": ["T3"]}), "routes.R2", "misses task(s)"),
    "route repeats a task": (lambda p: p.update(routes={"R2": ["T3", "T3", "T2"]}), "routes.R2[1]", "listed twice"),
    "route of an unknown robot": (lambda p: p.update(routes={"R9": []}), "routes.R9", "unknown robot 'R9'"),
}


@pytest.mark.parametrize("case", sorted(PLAN_CASES))
def test_bad_plan(tmp_path, case):
    edit, key, fragment = PLAN_CASES[case]
    bad = edited(tmp_path, PLAN, "bad.plan.json", edit)
    proc = run_cli("simulate", CTX, bad)
    assert_one_line_error(proc, f"{bad}:", f" {key}: ", fragment)
    with pytest.raises(ConfigError) as info:
        ae.simulate(CTX, bad)
    assert info.value.key == key
    if case != "unknown key":
        assert isinstance(info.value, PlanError)


YAML_CASES = {
    "syntax": ("type: surveillance\nname: [a, b\n", "invalid YAML", None),
    "duplicate key": ("type: surveillance\nhumans: 5\nhumans: 6\n", "duplicate key (first at line 2)", "humans"),
    "humans zero": ("type: surveillance\nname: x\nhumans: 0\n", "greater than or equal to 1", "humans"),
    "unknown scenario type": ("type: survey\nname: x\n", "did you mean 'surveillance'", "type"),
    "unknown human model": ("type: surveillance\nhuman_model: {type: papr}\n", "did you mean 'paper'", "human_model.type"),
    "unknown human-model param": ("type: surveillance\nhuman_model:\n  type: paper\n  fatigue_clok: busy\n",
                                  "unknown parameter of 'paper'", "human_model.fatigue_clok"),
    "bad fatigue clock": ("type: surveillance\nhuman_model: {type: paper, fatigue_clock: awake}\n", "'shift' or 'busy'",
                          "human_model.fatigue_clock"),
    "unknown robot type": ("type: surveillance\nrobot_types: [uav, tank]\n", "unknown robot type 'tank'", "robot_types[1]"),
    "negative deadline": ("type: surveillance\ndeadline_s: -5\n", "greater than 0", "deadline_s"),
    "bool as int": ("type: surveillance\ntasks: true\n", "valid integer", "tasks"),
    "range reversed": ("type: surveillance\nhumans: {min: 9, max: 3}\n", "must be greater than min (9)", "humans.max"),
}


@pytest.mark.parametrize("case", sorted(YAML_CASES))
def test_bad_scenario_file(tmp_path, case):
    text, fragment, key = YAML_CASES[case]
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    proc = run_cli("generate", bad, "--seed", "0", "--count", "2", "--out", tmp_path / "out")
    assert_one_line_error(proc, f"{bad}:", fragment, *([f" {key}: "] if key else []))
    assert not (tmp_path / "out").exists()  # nothing written
    with pytest.raises(ConfigError):
        ae.load_scenario(bad)


def test_missing_files_and_unknown_names(tmp_path):
    assert_one_line_error(run_cli("simulate", tmp_path / "nope.json", PLAN), "nope.json", "no such file")
    assert_one_line_error(run_cli("generate", "setting_z", "--seed", "0", "--count", "1", "--out", tmp_path),
                          "no scenario file or known scenario named 'setting_z'", "setting_a")
    assert_one_line_error(run_cli("baseline", "randomm", CTX), "unknown baseline 'randomm'", "did you mean 'random'")
    assert_one_line_error(run_cli("simulate", CTX), "the following arguments are required: PLAN")


def test_generate_refuses_to_overwrite(tmp_path):
    out = tmp_path / "ctx"
    assert run_cli("generate", "setting_a", "--seed", "1", "--count", "2", "--out", out).returncode == 0
    before = (out / "000.context.json").read_text()
    proc = run_cli("generate", "setting_a", "--seed", "2", "--count", "2", "--out", out)
    assert_one_line_error(proc, "exist already", "--force")
    assert (out / "000.context.json").read_text() == before  # nothing lost


def test_validate_reports_every_bad_file_and_exits_2(tmp_path):
    good = tmp_path / "good.yaml"
    shutil.copy(ROOT / "scenarios" / "setting_b.yaml", good)
    bad = tmp_path / "bad.yaml"
    bad.write_text("type: surveillance\nhumans: -1\n")
    proc = run_cli("validate", good, bad, CTX, PLAN)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and f"{bad}:2:9 humans:" in proc.stderr
    assert proc.stdout.count("ok ") == 3


def test_validate_plan_against_context(tmp_path):
    bad = edited(tmp_path, PLAN, "bad.plan.json", PLAN_CASES["invents a human"][0])
    assert run_cli("validate", bad).returncode == 0  # structurally fine
    assert_one_line_error(run_cli("validate", bad, "--context", CTX), "assignments[1].nav")
