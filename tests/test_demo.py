"""``make demo`` end to end on toy settings, read back from its MLflow store; Ctrl-C once, then its resume.

In process (``demo.main``, what ``python -m aehrl_core.demo`` runs), in a folder of its own with the
demo's default store ``sqlite:///mlflow.db`` there (a copy of the pre-migrated one).
"""

from __future__ import annotations

import json

import pytest

from aehrl_core import demo
from aehrl_core.config.bundled import known_names
from aehrl_core.evaluate import logging as evaluation_logging
from aehrl_core.evaluate import runner
from helpers import sweep_runs

TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
        "validate_every": 1, "workers": 0, "threads": 1, "imitation.iterations": 1, "imitation.budget": 20,
        "imitation.steps": 2}  # one warm-start iteration (the demo's default is PPO alone), then PPO
ITERATIONS, EPISODES, BUDGET = 2, 2, 300
SMALL = ["--iterations", str(ITERATIONS), "--episodes", str(EPISODES), "--search-budget", str(BUDGET), "--quiet",
         *[a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]]
MODELS = {"aehrl4": "AeHRL4", "athrl4": "AtHRL4", "hrl4": "HRL4", "atrl": "AtRL"}
HYBRID = f"AeHRL4+aug8+samples4+polish{BUDGET // 8}"  # search from AeHRL4's plans, an eighth of the search's budget
CONTENDERS = [*MODELS.values(), HYBRID, "RA", "greedy", f"local_search@{BUDGET}"]


def _part_rows(folder) -> set[tuple]:
    """Every finished context in the evaluation's ``.parts`` files: (index, expected score, seconds to plan)."""
    rows = [json.loads(line) for path in folder.glob("*.jsonl") for line in path.read_text().splitlines()]
    return {(r["index"], r["expected"], r["seconds"]) for r in rows}


def _report_rows(report: dict) -> set[tuple]:
    return {(n, c["per_context"]["expected"][n], c["per_context"]["seconds"][n])
            for c in report["contenders"] for n in range(report["episodes"])}


@pytest.mark.slow(seconds=32)
def test_demo_interrupted_in_evaluation_resumes_and_a_finished_demo_redoes_nothing(tmp_path, monkeypatch, capsys,
                                                                                   mlflow_store, one_torch_thread):
    from mlflow.tracking import MlflowClient

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)  # the demo's default: sqlite:///mlflow.db here
    uri = mlflow_store(tmp_path)
    out = tmp_path / "demo"
    # each evaluation run's own timeline and map (21 figures, most of the demo's time here) are checked by
    # tests/evaluate/test_mlflow_server.py; the demo's pictures below are still drawn
    monkeypatch.setattr(evaluation_logging, "_pictures", lambda *args: [])
    plan_baseline = runner._run_baseline

    def ctrl_c_in_local_search(scenario, name, index, seed, budget):
        if name == "local_search" and index == 1:  # the last contender, its first context done
            raise KeyboardInterrupt
        return plan_baseline(scenario, name, index, seed, budget)

    monkeypatch.setattr(runner, "_run_baseline", ctrl_c_in_local_search)
    assert demo.main(SMALL) == 130
    assert "interrupted; run it again to resume" in capsys.readouterr().err
    # the warm-start iteration's teacher searched once for the four models
    assert len(list((out / "teacher").glob("teacher-*.npz"))) == 1
    finished = _part_rows(out / "evaluation-setting_a.json.parts")
    assert len(finished) == 7 * EPISODES + 1
    assert not (out / "evaluation-setting_a.json").exists() and sweep_runs(uri, None, "evaluation") == []
    monkeypatch.setattr(runner, "_run_baseline", plan_baseline)

    assert demo.main(SMALL) == 0
    printed = capsys.readouterr().out
    assert printed.count("already trained") == 4 and "2/3 evaluating" in printed
    report = json.loads((out / "evaluation-setting_a.json").read_text())
    assert [c["label"] for c in report["contenders"]] == CONTENDERS and report["episodes"] == EPISODES
    assert finished < _report_rows(report)  # finished contexts kept as they were: not planned (nor timed) again
    for label in CONTENDERS:
        assert f"| {label} |" in printed
    for picture in ("pictures/aehrl4-setting_a-timeline.png", "pictures/aehrl4-setting_a-map.png",
                    "pictures/aehrl4-setting_a-attention.png", "comparison-setting_a/pareto.png"):
        assert (out / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "demo/comparison-setting_a/pareto.png" in printed
    hybrid, plain = (next(c for c in report["contenders"] if c["label"] == label) for label in (HYBRID, "AeHRL4"))
    assert (hybrid["source"], hybrid["augment"], hybrid["samples"], hybrid["polish"]) == (plain["source"], 8, 4, 37)
    assert all(h >= p - 1e-9 for h, p in zip(hybrid["per_context"]["expected"], plain["per_context"]["expected"]))

    # the store: one finished training run per model, every iteration's metrics; one evaluation run per contender
    client = MlflowClient(uri)
    trains = {r.data.tags["aehrl.model"]: r for r in sweep_runs(uri, None, "train")}
    assert sorted(trains) == sorted(MODELS.values())
    for name, label in MODELS.items():
        run = trains[label]
        assert run.info.status == "FINISHED" and run.data.tags["aehrl.setting"] == "setting_a"
        jsonl = [json.loads(line) for line in (out / "runs" / "setting_a" / name / "metrics.jsonl").read_text().splitlines()]
        history = {m.step: m.value for m in client.get_metric_history(run.info.run_id, "train/score_mean")}
        assert history == {row["iteration"]: row["train/score_mean"] for row in jsonl}
        assert sorted(history) == list(range(ITERATIONS))
    evaluations = {r.data.tags["aehrl.model"]: r for r in sweep_runs(uri, None, "evaluation")}
    assert sorted(evaluations) == sorted(CONTENDERS)
    for contender in report["contenders"]:
        run = evaluations[contender["label"]]
        assert run.info.status == "FINISHED" and run.data.tags["aehrl.episodes"] == str(EPISODES)
        assert run.data.metrics["eval/aps"] == pytest.approx(contender["summary"]["aps"], abs=1e-9)
        if contender["kind"] == "learned":  # the hybrid's too: AeHRL4's training run
            assert run.data.tags["aehrl.train_run_id"] == trains[contender["label"].partition("+")[0]].info.run_id

    before = (out / "evaluation-setting_a.json").read_bytes()
    assert demo.main(SMALL) == 0  # finished: nothing trained, evaluated or logged again
    printed = capsys.readouterr().out
    assert printed.count("already trained") == 4 and "2/3 already evaluated" in printed
    assert (out / "evaluation-setting_a.json").read_bytes() == before
    assert len(sweep_runs(uri, None, "train")) == 4 and len(sweep_runs(uri, None, "evaluation")) == len(CONTENDERS)


@pytest.mark.parametrize("args, message", [
    (["--iterations", "0"], "demo: --iterations must be at least 1, got 0"),
    (["--search-budget", "-5"], "demo: --search-budget must be at least 1, got -5"),
    (["--set", "lr"], "demo: --set: expected KEY=VALUE, got 'lr'"),
    (["--scenario", "setting_z"], "demo: setting_z: no scenario file or known scenario named 'setting_z' (known: "
                                  f"{', '.join(known_names('scenarios'))})"),
])
def test_bad_demo_options_stop_it_in_one_line(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    assert demo.main(args) == 2
    captured = capsys.readouterr()
    assert captured.err.strip() == message and "Traceback" not in captured.out + captured.err
    assert not (tmp_path / "demo").exists()


@pytest.mark.slow(seconds=12)
def test_demo_on_another_setting_trains_evaluates_and_names_its_files_by_it(tmp_path, monkeypatch, capsys,
                                                                          mlflow_store, one_torch_thread):
    monkeypatch.chdir(tmp_path)
    uri = mlflow_store(tmp_path)
    # by its absolute URI: MLflow keeps the store of the relative default open per process (the test above's)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    monkeypatch.setattr(evaluation_logging, "_pictures", lambda *args: [])  # as above
    monkeypatch.setattr(demo, "MODELS", (("aehrl4", ITERATIONS),))  # one model is enough to follow the setting
    out = tmp_path / "demo"
    assert demo.main([*SMALL, "--scenario", "setting_a_30min"]) == 0
    printed = capsys.readouterr().out
    assert "1/3 training on setting_a_30min" in printed and "2/3 evaluating on 2 unseen contexts of setting_a_30min" \
        in printed
    report = json.loads((out / "evaluation-setting_a_30min.json").read_text())
    assert report["setting"] == "setting_a_30min" and report["scenario"]["deadline_s"] == 1800
    assert [c["label"] for c in report["contenders"]] == ["AeHRL4", *CONTENDERS[4:]]
    assert (out / "comparison-setting_a_30min" / "pareto.png").is_file()
    state = json.loads((out / "runs" / "setting_a_30min" / "aehrl4" / "metrics.jsonl").read_text().splitlines()[-1])
    assert state["iteration"] == ITERATIONS - 1
    assert (out / "comparison-setting_a_30min" / "comparison.md").read_text().count("setting_a_30min") >= 1
    for picture in ("timeline", "map", "attention"):
        assert (out / "pictures" / f"aehrl4-setting_a_30min-{picture}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "runs" / "setting_a").exists() and not (out / "evaluation-setting_a.json").exists()
    runs = sweep_runs(uri, None, "train") + sweep_runs(uri, None, "evaluation")
    assert {r.data.tags["aehrl.setting"] for r in runs} == {"setting_a_30min"}
