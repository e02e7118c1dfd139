"""Ctrl-C at each moment that matters, then the resume: a training and an evaluation, each stopped while it
works and while it logs to MLflow.

Each test sends this process a real SIGINT at one chosen moment (inside a patched call, before the call goes
on), so what runs is what a user's Ctrl-C runs there: the handler, any deferral, the clean-up. After the resume
the store holds exactly one run per training and per contender, each FINISHED with everything a finished run has.
"""

from __future__ import annotations

import argparse
import json
import os
import signal

import pytest

import aehrl_core as ae
from aehrl_core.demo import jobs as demo
from aehrl_core.evaluate.runner import evaluate
from aehrl_core.signals import keyboard_interrupts
from aehrl_core.tracking import Tracker
from aehrl_core.train import checkpoint as ck
from aehrl_core.train import run as train_run
from helpers import TINY, CtrlCInItsFinaliser, metric_steps, sweep_runs

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGINT to oneself is POSIX's")

ITERATIONS = 2


@pytest.fixture(autouse=True)
def _ctrl_c_raises():
    """Ctrl-C raises KeyboardInterrupt here as in a terminal's foreground process, even where the test runner
    was started with SIGINT ignored (a background job)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def ctrl_c_at(monkeypatch, owner, name: str, call: int = 1, dropped: bool = False) -> list[int]:
    """Patch ``owner.name`` so that its ``call``-th call gets Ctrl-C as it begins (``dropped``: while a finaliser
    runs, where Python drops the KeyboardInterrupt and the call goes on); returns the calls seen."""
    original = getattr(owner, name)
    calls: list[int] = []

    def patched(*args, **kwargs):
        calls.append(len(calls) + 1)
        if len(calls) == call:
            if dropped:
                CtrlCInItsFinaliser()
            else:
                os.kill(os.getpid(), signal.SIGINT)
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, patched)
    return calls


def _train(out, uri, **kwargs):
    return ae.train_model("hrl2", "setting_a", iterations=ITERATIONS, seed=1, out=out, tracking_uri=uri,
                          overrides=TINY, progress=False, **kwargs)


def _resume(out, uri):
    return ae.train_model(resume=out, tracking_uri=uri, progress=False)


def _finished_run(uri: str, out) -> str:
    """The one training run in the store, checked to be everything a finished run is; its id."""
    from mlflow.tracking import MlflowClient

    (run,) = sweep_runs(uri, None, "train")
    client = MlflowClient(uri)
    assert run.info.status == "FINISHED"
    assert metric_steps(uri, run.info.run_id) == list(range(ITERATIONS))  # each iteration logged once
    assert len(client.get_metric_history(run.info.run_id, "best/score_mean")) == 1
    assert {"model", "curve.png", ck.HISTORY} <= {a.path for a in client.list_artifacts(run.info.run_id)}
    state = ck.load_tensors(out / ck.STATE)
    assert json.loads(state["run"])["finished"] and int(state["trainer"]["iteration"]) == ITERATIONS
    return run.info.run_id


@pytest.mark.slow(seconds=12)
@pytest.mark.parametrize("moment", ["starting its MLflow run", "training", "logging its model",
                                    "ending its MLflow run"])
def test_a_training_stopped_at_any_moment_resumes_to_one_finished_run(moment, tmp_path, monkeypatch, mlflow_store,
                                                                     one_torch_thread):
    from aehrl_core.train import pyfunc

    uri, out = mlflow_store(), tmp_path / "run"
    where = {"starting its MLflow run": (Tracker, "log_params", 1), "training": (train_run, "_iterate", 2),
             "logging its model": (pyfunc, "log_model", 1), "ending its MLflow run": (Tracker, "end", 1)}[moment]
    calls = ctrl_c_at(monkeypatch, *where)
    with pytest.raises(KeyboardInterrupt) as stopped:
        _train(out, uri)
    assert calls, "the moment was never reached"
    assert getattr(stopped.value, "resume", None) in (None, f"aehrl train --resume {out}")
    (run,) = sweep_runs(uri, None, "train")
    state = json.loads(ck.load_tensors(out / ck.STATE)["run"])  # a folder to resume, from the run's first moment
    assert state["run_id"] == run.info.run_id
    if moment == "ending its MLflow run":  # the end was let through: finished in MLflow and in the folder
        assert run.info.status == "FINISHED" and state["finished"]
    else:
        assert run.info.status == "KILLED" and not state.get("finished")
    monkeypatch.undo()

    _resume(out, uri)
    assert _finished_run(uri, out) == run.info.run_id  # the same run, resumed


@pytest.mark.slow(seconds=8)
@pytest.mark.parametrize("moment", [("planning", 1), ("logging the first contender", 1),
                                    ("logging the second contender", 2), ("starting the second contender's run", 2)])
def test_an_evaluation_stopped_at_any_moment_resumes_to_one_finished_run_per_contender(moment, tmp_path,
                                                                                      monkeypatch, mlflow_store):
    from aehrl_core.evaluate import pool

    uri, out = mlflow_store(), tmp_path / "eval.json"
    what, call = moment
    where = {"planning": (pool, "run_baseline"), "starting the second contender's run": (Tracker, "start")}.get(
        what, (Tracker, "log_artifact"))
    ctrl_c_at(monkeypatch, *where, call=call if what != "planning" else 3)
    args = {"episodes": 2, "seed": 3, "out": out, "workers": 0, "tracking_uri": uri, "progress": False}
    with pytest.raises(KeyboardInterrupt):
        evaluate(["greedy", "random"], "setting_a", **args)
    assert not out.exists()  # a report marks a finished and logged evaluation
    monkeypatch.undo()
    before = {r.data.tags["aehrl.model"]: r.info for r in sweep_runs(uri, None, "evaluation")}

    report = evaluate(["greedy", "random"], "setting_a", **args)
    runs = sweep_runs(uri, None, "evaluation")
    assert sorted(r.data.tags["aehrl.model"] for r in runs) == ["RA", "greedy"]  # one run per contender
    for r in runs:
        assert r.info.status == "FINISHED" and r.data.tags["aehrl.evaluation_id"] == report["evaluation_id"]
        assert r.data.metrics["eval/aps"] == next(c["summary"]["aps"] for c in report["contenders"]
                                                  if c["label"] == r.data.tags["aehrl.model"])
        if r.data.tags["aehrl.model"] in before:
            assert r.info.run_id == before[r.data.tags["aehrl.model"]].run_id  # kept or resumed, not made again
    assert not out.with_name(out.name + ".parts").exists()


@pytest.mark.slow(seconds=8)
def test_a_ctrl_c_dropped_in_a_finaliser_stops_a_training_at_its_next_iteration(tmp_path, monkeypatch, mlflow_store,
                                                                               one_torch_thread):
    uri, out = mlflow_store(), tmp_path / "run"
    calls = ctrl_c_at(monkeypatch, train_run, "_iterate", dropped=True)
    with pytest.raises(KeyboardInterrupt) as stopped, keyboard_interrupts():  # as every aehrl command runs
        _train(out, uri)
    assert calls == [1]  # the iteration it came in ran to its end, and the next one never began
    assert stopped.value.resume == f"aehrl train --resume {out}"
    assert int(ck.load_tensors(out / ck.STATE)["trainer"]["iteration"]) == 1
    monkeypatch.undo()
    _resume(out, uri)
    _finished_run(uri, out)


@pytest.mark.slow(seconds=4)
def test_a_ctrl_c_dropped_in_a_finaliser_stops_an_evaluation_at_its_next_context(tmp_path, monkeypatch, mlflow_store):
    from aehrl_core.evaluate import pool

    uri, out = mlflow_store(), tmp_path / "eval.json"
    calls = ctrl_c_at(monkeypatch, pool, "run_baseline", dropped=True)
    args = {"episodes": 3, "seed": 3, "out": out, "workers": 0, "tracking_uri": uri, "progress": False}
    with pytest.raises(KeyboardInterrupt), keyboard_interrupts():
        evaluate(["greedy"], "setting_a", **args)
    assert calls == [1] and not out.exists()
    (parts,) = out.with_name(out.name + ".parts").glob("*.jsonl")
    (first,) = [json.loads(line) for line in parts.read_text().splitlines()]
    assert first["index"] == 0  # the context it came in was finished and kept; the next one never began
    monkeypatch.undo()
    report = evaluate(["greedy"], "setting_a", **args)
    assert report["contenders"][0]["per_context"]["seconds"][0] == first["seconds"]  # read back, not planned again


def test_a_ctrl_c_dropped_in_a_finaliser_stops_aehrl_generate_at_its_next_context(tmp_path, monkeypatch, capsys):
    from aehrl_core.cli import main

    calls = ctrl_c_at(monkeypatch, ae, "dump_data", dropped=True)
    out = tmp_path / "contexts"
    assert main(["generate", "setting_a", "--seed", "0", "--count", "5", "--out", str(out), "--quiet"]) == 130
    assert capsys.readouterr().err.strip() == "aehrl generate: interrupted; run it again to resume"
    assert calls == [1] and sorted(p.name for p in out.iterdir()) == ["000.context.json"]


@pytest.mark.slow(seconds=6)
def test_the_demo_trains_again_a_finished_run_whose_mlflow_run_did_not_finish(tmp_path, mlflow_store,
                                                                             one_torch_thread):
    from mlflow.tracking import MlflowClient

    uri, out = mlflow_store(), tmp_path / "run"
    _train(out, uri)
    args = argparse.Namespace(scenario="setting_a", seed=1, episodes=2)
    tracker = Tracker(uri)
    step, note = demo._train_step("hrl2", ITERATIONS, out, args, {}, tracker)
    assert step is None and note.startswith("already trained")
    run_id = _finished_run(uri, out)
    MlflowClient(uri).set_terminated(run_id, "KILLED")  # e.g. a store restored from before its end
    step, note = demo._train_step("hrl2", ITERATIONS, out, args, {}, tracker)
    assert step == ("train", {"resume": str(out), "iterations": ITERATIONS, "progress": False})

    report = tmp_path / "eval.json"
    evaluate(["greedy"], "setting_a", episodes=2, seed=1, out=report, workers=0, tracking_uri=uri, progress=False)
    assert demo._evaluated(report, ["greedy"], args, tracker)
    (run,) = sweep_runs(uri, None, "evaluation")
    MlflowClient(uri).set_terminated(run.info.run_id, "FAILED")
    assert not demo._evaluated(report, ["greedy"], args, tracker)
