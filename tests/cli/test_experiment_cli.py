"""``aehrl evaluate`` and ``aehrl compare`` on bad input: exit 2, one line naming what is wrong; the pages
``aehrl ui`` prints.

One real subprocess per command (what a user runs); the other cases go through the same ``main()``
in-process, which is what the subprocess runs, without paying torch's import each time.
"""

from __future__ import annotations

import json
import urllib.parse

import pytest

from helpers import assert_one_line_error, run_cli, run_process

QUICK = ["--episodes", "2", "--no-tracking", "--quiet"]


def test_evaluate_unknown_baseline_in_a_subprocess(tmp_path):
    proc = run_process("evaluate", "randm", *QUICK, cwd=tmp_path)
    assert_one_line_error(proc, "aehrl evaluate:", "'randm'", "did you mean 'random'")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args, fragments", [
    (["no-such-checkpoint", *QUICK], ["'no-such-checkpoint'", "neither a checkpoint directory nor a baseline"]),
    (["local_search@x", *QUICK], ["'local_search@x'", "whole number"]),
    (["local_search@0", *QUICK], ["'local_search@0'", "at least 1"]),  # was a ValueError traceback
    (["random", "greedy", "random", *QUICK], ["'random' is listed twice (contenders 1 and 3)"]),  # was relabelled
    (["greedy", "./greedy", *QUICK], ["'./greedy' is listed twice (contenders 1 and 2)"]),
    (["random", "--episodes", "0", "--no-tracking"], ["--episodes"]),
    (["random", "--episodes", "x", "--no-tracking"], ["--episodes", "invalid int value: 'x'"]),
    (["random", "--seed", "-1", "--no-tracking"], ["--seed"]),
    (["random", "--samples", "0", "--no-tracking"], ["--samples must be at least 1"]),
    (["random", "--scenario", "setting_z", *QUICK], ["setting_z", "setting_a, setting_a_30min, setting_b"]),
    (["random", "--out", "a-file/report.json", *QUICK], ["--out", "a-file"]),
    (["random", "--typo", *QUICK], ["unrecognized arguments: --typo"]),
])
def test_evaluate_bad_input(tmp_path, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a-file").write_text("")
    proc = run_cli("evaluate", *args)
    assert_one_line_error(proc, *fragments)
    assert [p.name for p in tmp_path.iterdir()] == ["a-file"]  # no report, no evaluations/ folder


def test_compare_missing_report_in_a_subprocess(tmp_path):
    proc = run_process("compare", tmp_path / "missing.json", "--out", tmp_path / "out")
    assert_one_line_error(proc, "aehrl compare:", "missing.json")
    assert not (tmp_path / "out").exists()  # nothing created before the reports are read


@pytest.mark.parametrize("name, text, fragments", [
    ("not-json.json", "not json", ["not-json.json", "not a readable evaluation report"]),
    ("other.json", json.dumps({"format": "something-else/1"}), ["other.json", "not an aehrl-evaluation/1 file"]),
    ("list.json", "[]", ["list.json"]),
])
def test_compare_bad_report(tmp_path, monkeypatch, name, text, fragments):
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_text(text)
    proc = run_cli("compare", name, "--out", "out")
    assert_one_line_error(proc, "aehrl compare:", *fragments)
    assert not (tmp_path / "out").exists()  # no folder, table, CSV or chart


@pytest.mark.parametrize("args, fragments", [
    (["report.json"], ["the following arguments are required: --out"]),
    (["report.json", "--out", "a-file"], ["--out a-file", "not a folder"]),
    (["report.json", "--out", "out", "--seed", "-1"], ["--seed must be non-negative"]),
])
def test_compare_bad_arguments(tmp_path, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a-file").write_text("")
    (tmp_path / "report.json").write_text("{}")
    proc = run_cli("compare", *args)
    assert_one_line_error(proc, *fragments)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "report.json"]


def test_ui_prints_the_chart_view_of_the_evaluation_runs_best_first(tmp_path, monkeypatch, mlflow_store):
    """The second line is the chart view (``eval/aps`` a bar per contender): its query is the UI's own view state,
    and its search and order are ones the store answers with the evaluation runs, the highest ``eval/aps`` first.
    The server is stood in for here; tests/evaluate/test_mlflow_server.py starts a real one."""
    from mlflow.tracking import MlflowClient

    import aehrl_core.cli.experiment as experiment

    class Answered:  # a server that answered, then stopped
        def wait(self) -> int:
            return 0

    stopped = []
    monkeypatch.setattr(experiment, "start_server", lambda uri, port: (Answered(), f"http://127.0.0.1:{port}"))
    monkeypatch.setattr(experiment, "stop_server", stopped.append)
    uri = mlflow_store()
    proc = run_cli("ui", "--port", "5999", "--tracking-uri", uri, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert len(stopped) == 1
    runs, charts = proc.stdout.splitlines()
    client = MlflowClient(uri)
    experiment_id = client.get_experiment_by_name("aehrl").experiment_id
    assert runs.split(" at ")[1].split()[0] == f"http://127.0.0.1:5999/#/experiments/{experiment_id}/runs"
    assert charts.startswith("eval/aps of every evaluated contender, side by side: ")
    page, _, query = charts.split(": ", 1)[1].partition("?")
    assert page == f"http://127.0.0.1:5999/#/experiments/{experiment_id}/runs"
    view = {k: v for k, [v] in urllib.parse.parse_qs(query, strict_parsing=True).items()}
    assert view == {"compareRunsMode": "CHART", "searchFilter": "tags.aehrl.kind = 'evaluation'",
                    "orderByKey": "metrics.`eval/aps`", "orderByAsc": "false"}
    for name, kind, aps in (("eval RA", "evaluation", 147.3), ("AeHRL4-setting_a-s0", "train", None),
                            ("eval greedy", "evaluation", 730.9)):
        run = client.create_run(experiment_id, run_name=name, tags={"aehrl.kind": kind})
        if aps is not None:
            client.log_metric(run.info.run_id, "eval/aps", aps)
    shown = client.search_runs([experiment_id], view["searchFilter"], order_by=[f"{view['orderByKey']} DESC"])
    assert [r.info.run_name for r in shown] == ["eval greedy", "eval RA"]
