"""Bad arguments, unwritable outputs and unusable tracking stores: exit 2, one line, at once, nothing written.

Where the Python API takes the same argument, it raises the project's error type (still a
``ValueError`` where it was one before).
"""

from __future__ import annotations

import json
import socket
import time

import pytest

import aehrl_core as ae
from aehrl_core.errors import AehrlError, ArgumentError, ConfigError
from aehrl_core.tracking import Tracker
from helpers import EXAMPLES, ROOT, assert_one_line_error, run_cli

CTX = EXAMPLES / "02-queue-for-one-operator.context.json"
PLAN = EXAMPLES / "02-queue-for-one-operator.plan.json"
#: a path under a regular file: no folder can ever be made there
UNDER_A_FILE = CTX / "out"


def _outs(kind: str) -> dict[str, str]:
    suffix = {"plan": "p.json", "picture": "p.png", "dir": "d"}[kind]
    return {"/proc": f"/proc/x/{suffix}", "under a file": f"{UNDER_A_FILE}/{suffix}"}


OUT_CASES = {
    "baseline": (("baseline", "random", CTX, "--out"), "plan"),
    "generate": (("generate", "setting_a", "--seed", "0", "--count", "2", "--out"), "dir"),
    "plot timeline": (("plot", "timeline", CTX, PLAN, "--out"), "picture"),
    "plot map": (("plot", "map", CTX, PLAN, "--out"), "picture"),
    "train": (("train", "hrl2", "--iterations", "1", "--no-tracking", "--out"), "dir"),
    "compare": (("compare", "nothing.json", "--out"), "dir"),
}


@pytest.mark.parametrize("where", ["/proc", "under a file"])
@pytest.mark.parametrize("command", sorted(OUT_CASES))
def test_unwritable_out(command, where):
    args, kind = OUT_CASES[command]
    out = _outs(kind)[where]
    proc = run_cli(*args, out)
    assert_one_line_error(proc, f"--out {out}:", "/proc" if where == "/proc" else "is a file, not a folder")


def test_unwritable_evaluate_report_is_refused_before_the_evaluation(tmp_path):
    start = time.monotonic()
    proc = run_cli("evaluate", "local_search", "--episodes", "500", "--no-tracking", "--out", "/proc/e.json")
    assert_one_line_error(proc, "--out /proc/e.json:")
    assert time.monotonic() - start < 30  # 500 local searches would take many minutes


BAD_ARGUMENTS = {
    "simulate --seed -3": (("simulate", CTX, PLAN, "--seed", "-3"), "seed must be a non-negative integer, got -3"),
    "baseline --budget -5": (("baseline", "local_search", CTX, "--budget", "-5"), "budget must be at least 1, got -5"),
    "baseline --budget 0": (("baseline", "local_search", CTX, "--budget", "0"), "budget must be at least 1, got 0"),
    "baseline --seed -1": (("baseline", "random", CTX, "--seed", "-1"), "seed must be a non-negative integer"),
    "train --device banana": (("train", "hrl2", "--no-tracking", "--device", "banana"), "--device banana: not a device"),
    "train --seed -1": (("train", "hrl2", "--no-tracking", "--seed", "-1"), "--seed must be non-negative"),
    "evaluate --episodes 0": (("evaluate", "random", "--no-tracking", "--episodes", "0"), "--episodes must be at least 1"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGUMENTS))
def test_bad_argument(case, tmp_path):
    args, fragment = BAD_ARGUMENTS[case]
    assert_one_line_error(run_cli(*args, cwd=tmp_path), fragment)
    assert list(tmp_path.iterdir()) == []  # no run folder, no plan, no store


@pytest.mark.parametrize("argv", [("train", "hrl2", "--iteration", "1", "--no-tracking"),
                                  ("generate", "setting_a", "--for", "--seed", "0", "--count", "1", "--out", "x"),
                                  ("evaluate", "random", "--episode", "1", "--no-tracking"),
                                  ("plot", "timeline", CTX, PLAN, "--out", "x.png", "--titl", "T")])
def test_abbreviated_options_are_refused(argv, tmp_path):
    bad = next(a for a in argv if a in ("--iteration", "--for", "--episode", "--titl"))
    proc = run_cli(*argv, cwd=tmp_path)
    assert_one_line_error(proc, "unrecognized arguments", bad, "did you mean --")
    assert list(tmp_path.iterdir()) == []


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # nobody listens once it is closed


TRACKING_CASES = {
    "unknown scheme": ("foo://bar", "unknown scheme 'foo'"),
    "SQLite with one slash": ("sqlite:/x.db", "not a database URL"),
    "SQLite in a missing folder": ("sqlite:////nonexistent-aehrl/x.db", "does not exist"),
    "a path (file store)": ("mlruns", "file store is not supported"),
    "unreachable server": ("http://127.0.0.1:{port}", "cannot be reached"),
}


@pytest.mark.parametrize("command", ["train", "evaluate"])
@pytest.mark.parametrize("case", sorted(TRACKING_CASES))
def test_bad_tracking_uri_is_refused_within_seconds(command, case, tmp_path, monkeypatch):
    uri, fragment = TRACKING_CASES[case]
    uri = uri.format(port=_closed_port())
    args = ("train", "hrl2", "--iterations", "1") if command == "train" else \
        ("evaluate", "local_search", "--episodes", "500")  # minutes of search if it were checked afterwards
    monkeypatch.chdir(tmp_path)
    start = time.monotonic()
    proc = run_cli(*args, "--tracking-uri", uri)  # in process: the check's time, not torch's import
    assert_one_line_error(proc, uri, fragment)
    assert time.monotonic() - start < 10  # the reachability check's own limit is 5 s
    assert "file store" not in proc.stderr or case == "a path (file store)"
    assert list(tmp_path.iterdir()) == []


def test_tracker_api_refuses_an_unreachable_server():
    uri = f"http://127.0.0.1:{_closed_port()}"
    start = time.monotonic()
    with pytest.raises(AehrlError, match="cannot be reached"):
        Tracker(uri)
    assert time.monotonic() - start < 10


# -- the Python API ---------------------------------------------------------------------------------

API_CASES = {
    "simulate(seed=-1)": (lambda: ae.simulate(CTX, PLAN, seed=-1), "seed must be a non-negative integer, got -1"),
    "simulate(fidelity=...)": (lambda: ae.simulate(CTX, PLAN, fidelity="exact"), "unknown fidelity 'exact'"),
    "baseline(budget=0)": (lambda: ae.baseline("local_search", CTX, budget=0), "budget must be at least 1, got 0"),
    "baseline(seed=-1)": (lambda: ae.baseline("random", CTX, seed=-1), "seed must be a non-negative integer"),
    "generate(count=-1)": (lambda: ae.generate("setting_a", seed=0, count=-1), "count must be a non-negative"),
    "generate(split=...)": (lambda: ae.generate("setting_a", seed=0, count=1, split="eval"),
                            "unknown split 'eval'; did you mean 'evaluation'?"),
    "generate(start=-1)": (lambda: ae.generate("setting_a", seed=0, count=1, start=-1), "start must be"),
    "context(split=...)": (lambda: ae.load_scenario("setting_a").context("tarin", seed=0, index=0),
                           "unknown split 'tarin'; did you mean 'train'?"),
    "context(index=-1)": (lambda: ae.load_scenario("setting_a").context("train", seed=0, index=-1),
                          "index must be a non-negative integer, got -1"),
    "context(seed=-1)": (lambda: ae.load_scenario("setting_a").context("train", seed=-1, index=0),
                         "seed must be a non-negative integer, got -1"),
}


@pytest.mark.parametrize("case", sorted(API_CASES))
def test_api_bad_argument_raises_the_project_error_still_a_value_error(case):
    call, fragment = API_CASES[case]
    with pytest.raises(ArgumentError) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, AehrlError)
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_load_context_of_json_text_says_what_to_pass():
    text = CTX.read_text()
    with pytest.raises(ConfigError, match=r"looks like JSON or YAML .*json.loads\(text\)"):
        ae.load_context(text)
    assert ae.load_context(json.loads(text)).tasks  # what the message advises works


def test_unreadable_file_is_one_line(tmp_path):
    long_name = tmp_path / ("x" * 300 + ".json")
    with pytest.raises(ConfigError, match="cannot read it"):
        ae.load_context(long_name)
    assert_one_line_error(run_cli("simulate", long_name, PLAN), "cannot read it")


# -- files: JSON duplicate keys, the trainer block, heads and d ---------------------------------------

def test_json_duplicate_keys_are_refused_like_yaml_ones(tmp_path):
    text = CTX.read_text()
    bad = tmp_path / "dup.context.json"
    bad.write_text(text.replace('"id": "T1"', '"id": "T1", "id": "T9"', 1))
    line = next(n for n, row in enumerate(bad.read_text().splitlines(), 1) if '"T9"' in row)
    proc = run_cli("simulate", bad, PLAN)
    assert_one_line_error(proc, f"{bad}:{line}:", "tasks[0].id", "duplicate key")
    with pytest.raises(ConfigError, match="duplicate key"):
        ae.load_context(bad)
    top = tmp_path / "top.context.json"
    top.write_text('{"humans": [], "humans": []}')
    assert_one_line_error(run_cli("validate", top), f"{top}:1:", "humans: duplicate key")


def _hierarchy(tmp_path, name: str, edit) -> str:
    text = edit((ROOT / "hierarchies" / "aehrl4.yaml").read_text())
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_every_trainer_block_error_is_counted(tmp_path):
    bad = _hierarchy(tmp_path, "t.yaml", lambda t: t.replace("  type: ppo", "  type: ppo\n  lr: -1\n  epochs: 0\n"
                                                                              "  clip: wide"))
    proc = run_cli("validate", bad)
    assert_one_line_error(proc, f"{bad}:", "trainer.", "(and 2 more errors)")


def test_heads_must_divide_d(tmp_path):
    bad = _hierarchy(tmp_path, "h.yaml", lambda t: t.replace("{type: hca, heads: 2}", "{type: hca, heads: 3}", 1))
    proc = run_cli("validate", bad)
    assert_one_line_error(proc, f"{bad}:12:", "options[1].encoder.heads", "3 heads do not divide", "d=32",
                          "head_dim")
    fine = _hierarchy(tmp_path, "ok.yaml", lambda t: t.replace("{type: hca, heads: 2}",
                                                               "{type: hca, heads: 3, head_dim: 8}", 1))
    assert run_cli("validate", fine).returncode == 0
