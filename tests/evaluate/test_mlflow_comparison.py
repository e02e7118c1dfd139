"""The UI's comparison at a glance: every contender's ``eval/aps`` among the top-level runs.

MLflow's runs table and chart view show top-level runs and collapse children; a default UI search is
``search_runs`` over the experiment's runs without a parent. Checked against a real server, with the
evaluation run as the ``aehrl evaluate`` command starts it (its entry point in ``mlflow.source.name``).
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from evaluate.test_mlflow_server import TINY

import aehrl_core as ae
from aehrl_core import tracking
from aehrl_core.evaluate import logging as evaluation_logging
from aehrl_core.evaluate.runner import evaluate
from aehrl_core.tracking import (
    EXPERIMENT_KIND,
    SOURCE_TYPE,
    TAG_EXPERIMENT_KIND,
    TAG_GIT_COMMIT,
    TAG_PARENT,
    TAG_SOURCE_NAME,
    TAG_SOURCE_TYPE,
    entry_point,
    git_commit,
    start_server,
    stop_server,
)


@pytest.mark.slow(seconds=25)
def test_all_four_contenders_side_by_side_among_the_top_level_runs(tmp_path, monkeypatch, mlflow_store):
    from mlflow.tracking import MlflowClient

    proc, url = start_server(mlflow_store(), artifacts=tmp_path / "artifacts",
                             log=tmp_path / "server.log")
    try:
        trained = {name: ae.train_model(name, "setting_a", iterations=1, out=tmp_path / name, tracking=True,
                                        tracking_uri=url, progress=False, overrides=TINY)
                   for name in ("aehrl4", "atrl")}
        # as `aehrl evaluate` would (in process: a subprocess doubles the test's time with its imports); each
        # run's pictures (ten figures, most of the time here) are checked by test_mlflow_server.py
        monkeypatch.setattr(sys, "argv", ["/venv/bin/aehrl", "evaluate", "..."])
        monkeypatch.setattr(evaluation_logging, "_pictures", lambda *args: [])
        report = evaluate([str(tmp_path / "aehrl4"), str(tmp_path / "atrl"), "random", "greedy"], "setting_a",
                          episodes=3, out=tmp_path / "eval.json", tracking_uri=url, progress=False, workers=0)
        monkeypatch.undo()
        aps = {c["label"]: c["summary"]["aps"] for c in report["contenders"]}
        assert sorted(aps) == ["AeHRL4", "AtRL", "RA", "greedy"]

        client = MlflowClient(tracking_uri=url)
        experiment = client.get_experiment_by_name("aehrl")
        assert experiment.tags[TAG_EXPERIMENT_KIND] == EXPERIMENT_KIND  # the UI opens on the runs

        top = client.search_runs([experiment.experiment_id], f"tags.`{TAG_PARENT}` IS NULL", max_results=100)
        everything = client.search_runs([experiment.experiment_id], max_results=100)
        assert {r.info.run_id for r in top} == {r.info.run_id for r in everything}  # nothing nested, hidden
        evals = {r.data.tags["aehrl.model"]: r for r in top if r.data.tags["aehrl.kind"] == "evaluation"}
        assert {label: run.data.metrics["eval/aps"] for label, run in evals.items()} == pytest.approx(aps)
        for label, run in evals.items():
            assert run.data.tags["aehrl.setting"] == "setting_a"
            assert run.data.tags["aehrl.contender"] == ("learned" if label in ("AeHRL4", "AtRL") else "baseline")
        for name, label in (("aehrl4", "AeHRL4"), ("atrl", "AtRL")):  # the link back to the training run
            assert evals[label].data.tags["aehrl.train_run_id"] == trained[name].run_id
        assert len(client.search_runs([experiment.experiment_id],
                                      f"tags.aehrl.train_run_id = '{trained['aehrl4'].run_id}'")) == 1

        commit = git_commit(tracking.PACKAGE_DIR)
        assert len(everything) == 6
        for run in everything:
            t = run.data.tags
            assert t[TAG_SOURCE_TYPE] == SOURCE_TYPE
            assert t[TAG_SOURCE_NAME] == ("aehrl evaluate" if t["aehrl.kind"] == "evaluation" else entry_point())
            assert t.get(TAG_GIT_COMMIT) == commit
    finally:
        stop_server(proc)


def test_an_experiment_from_before_the_kind_tag_gets_it(tmp_path, mlflow_store):
    from mlflow.tracking import MlflowClient

    uri = mlflow_store()
    MlflowClient(tracking_uri=uri).create_experiment("aehrl", artifact_location=str(tmp_path / "mlruns"))
    tracker = tracking.Tracker(uri)
    assert tracker.client.get_experiment(tracker.experiment_id).tags[TAG_EXPERIMENT_KIND] == EXPERIMENT_KIND


@pytest.mark.parametrize(("argv", "name"), [
    (["/venv/bin/aehrl", "train", "aehrl4"], "aehrl train"),
    (["/venv/bin/aehrl", "--help"], "aehrl"),
    ([str(tracking.PACKAGE_DIR / "__main__.py"), "evaluate", "random"], "aehrl evaluate"),
    ([str(tracking.PACKAGE_DIR / "cli" / "__main__.py"), "sweep", "grid.yaml"], "aehrl sweep"),
    ([str(tracking.PACKAGE_DIR / "demo" / "__main__.py"), "--quiet"], "python -m aehrl_core.demo"),
    (["/home/me/study.py", "--fast"], "study.py"),
    (["/venv/lib/site-packages/pytest/__main__.py", "-q"], "pytest"),
    (["-c"], "python"),
    ([""], "python"),
])
def test_the_entry_point_names_the_command(argv, name):
    assert entry_point(argv) == name


def test_the_commit_is_the_repository_head_and_absent_outside_one(tmp_path, monkeypatch):
    assert git_commit(tmp_path) is None
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    assert git_commit(tmp_path) is None  # a repository with no commit yet
    subprocess.run(["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q",
                    "--allow-empty", "-m", "x"], check=True)
    head = subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()
    assert git_commit(tmp_path / "missing", tmp_path) == head  # the first folder in a repository
    monkeypatch.setenv("PATH", str(tmp_path / "no-git-here"))
    assert git_commit(tmp_path) is None
    assert tracking.source_tags(["study.py"]) == {TAG_SOURCE_NAME: "study.py", TAG_SOURCE_TYPE: SOURCE_TYPE}
