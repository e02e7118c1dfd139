"""A real MLflow server: training and evaluation runs, their metrics and artifacts, read back over REST.

Also ``aehrl ui --port P``: it prints the page of the experiment's runs and its chart view, answers on that
port and stops (server included) when its process group gets SIGTERM.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request

import pytest

import aehrl_core as ae
from aehrl_core.cli.experiment import charts_url
from aehrl_core.evaluate.runner import evaluate
from aehrl_core.tracking import free_port, start_server, stop_server
from helpers import TINY



def get(url: str, endpoint: str, **query) -> dict:
    with urllib.request.urlopen(f"{url}{endpoint}?{urllib.parse.urlencode(query)}", timeout=30) as reply:
        return json.loads(reply.read())


def post(url: str, endpoint: str, body: dict) -> dict:
    request = urllib.request.Request(f"{url}{endpoint}", data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"}, method="POST")
    with urllib.request.urlopen(request, timeout=30) as reply:
        return json.loads(reply.read())


def tags(run: dict) -> dict[str, str]:
    return {t["key"]: t["value"] for t in run["data"].get("tags", [])}


def artifacts(url: str, run_id: str, path: str = "") -> list[str]:
    query = {"run_id": run_id, **({"path": path} if path else {})}
    return [f["path"] for f in get(url, "/api/2.0/mlflow/artifacts/list", **query).get("files", [])]


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(f"{url}/health", timeout=2) as reply:
            return reply.status == 200
    except OSError:
        return False


def _servers_on(port: int) -> list[int]:
    """Pids of ``mlflow server`` processes started with ``--port PORT`` (Linux /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as fh:
                    argv = fh.read().decode(errors="replace").split("\0")
            except OSError:
                continue
            if "mlflow" in argv and "server" in argv and str(port) in argv:
                found.append(int(entry))
    return found


@pytest.mark.slow(seconds=31)
def test_training_and_evaluation_runs_through_a_server(tmp_path, mlflow_store):
    proc, url = start_server(mlflow_store(), artifacts=tmp_path / "artifacts",
                             log=tmp_path / "server.log")
    try:
        assert url.startswith("http://127.0.0.1:")
        trained = ae.train_model("aehrl4", "setting_a", iterations=1, out=tmp_path / "ck", tracking=True,
                                 tracking_uri=url, progress=False, overrides=TINY)
        assert trained.run_id
        evaluate([str(trained.out), "random"], "setting_a", episodes=3, out=tmp_path / "eval.json",
                 tracking_uri=url, progress=False, workers=0)

        experiment = get(url, "/api/2.0/mlflow/experiments/get-by-name", experiment_name="aehrl")["experiment"]
        runs = post(url, "/api/2.0/mlflow/runs/search",
                    {"experiment_ids": [experiment["experiment_id"]], "max_results": 100})["runs"]
        by_kind: dict[str, list[dict]] = {}
        for run in runs:
            by_kind.setdefault(tags(run).get("aehrl.kind"), []).append(run)
        assert sorted(by_kind) == ["evaluation", "train"]

        # the training run: tags, finished, metrics per iteration, model files and the curve
        (train,) = by_kind["train"]
        assert train["info"]["run_id"] == trained.run_id
        assert train["info"]["status"] == "FINISHED"
        t = tags(train)
        assert (t["aehrl.model"], t["aehrl.setting"], t["aehrl.seed"]) == ("AeHRL4", "setting_a", "0")
        assert t["mlflow.runName"] == "AeHRL4-setting_a-s0"
        history = get(url, "/api/2.0/mlflow/metrics/get-history", run_id=trained.run_id,
                      metric_key="train/score_mean")["metrics"]
        assert [m["step"] for m in history] == [0]
        assert history[0]["value"] == pytest.approx(trained.last["train/score_mean"])
        latest = {m["key"] for m in train["data"]["metrics"]}
        assert {"train/score_mean", "val/score_mean", "losses/policy", "options/nav/entropy",
                "best/score_mean"} <= latest
        top = artifacts(url, trained.run_id)
        assert {"model", "curve.png", "metrics.jsonl"} <= set(top)
        assert {"model/MLmodel", "model/artifacts"} <= set(artifacts(url, trained.run_id, "model"))  # pyfunc
        assert set(artifacts(url, trained.run_id, "model/artifacts")) == {"model/artifacts/model.pt",
                                                                         "model/artifacts/model.yaml"}
        params = {p["key"]: p["value"] for p in train["data"]["params"]}
        assert params["seed"] == "0" and "trainer.lr" in params

        # the evaluation runs: one top-level run per contender, the learned one linked to its training run
        evals = {tags(r)["aehrl.model"]: r for r in by_kind["evaluation"]}
        assert sorted(evals) == ["AeHRL4", "RA"]
        report = json.loads((tmp_path / "eval.json").read_text())
        summaries = {c["label"]: c["summary"] for c in report["contenders"]}
        for label, run in evals.items():
            t = tags(run)
            assert run["info"]["status"] == "FINISHED"
            assert (t["aehrl.setting"], t["aehrl.episodes"], t["aehrl.eval_seed"]) == ("setting_a", "3", "0")
            metrics = {m["key"]: m["value"] for m in run["data"]["metrics"]}
            assert metrics["eval/aps"] == pytest.approx(summaries[label]["aps"])
            assert "eval/aps_std" in metrics and "eval/makespan_mean" in metrics
            assert "eval.json" in artifacts(url, run["info"]["run_id"])
            pictures = artifacts(url, run["info"]["run_id"], "pictures")
            assert {p.rsplit("-", 1)[1] for p in pictures} >= {"timeline.png", "map.png"}
        learned, ra = tags(evals["AeHRL4"]), tags(evals["RA"])
        assert learned["aehrl.train_run_id"] == trained.run_id
        assert "mlflow.parentRunId" not in learned and "mlflow.parentRunId" not in ra
        assert "pictures/AeHRL4-attention.png" in artifacts(url, evals["AeHRL4"]["info"]["run_id"], "pictures")

        # the filters docs/mlflow.md tells UI users to type
        def search(text: str) -> list[str]:
            found = post(url, "/api/2.0/mlflow/runs/search",
                         {"experiment_ids": [experiment["experiment_id"]], "filter": text})
            return [r["info"]["run_id"] for r in found.get("runs", [])]

        assert search("tags.aehrl.setting = 'setting_a' and tags.aehrl.kind = 'train'") == [trained.run_id]
        assert search(f"tags.aehrl.train_run_id = '{trained.run_id}'") == [evals["AeHRL4"]["info"]["run_id"]]
        assert len(search("tags.aehrl.kind = 'evaluation' and metrics.`eval/aps` > -1000")) == 2
    finally:
        stop_server(proc)
    assert proc.poll() is not None
    assert gone(proc.pid)
    assert not answers(url)


@pytest.mark.slow(seconds=24)
def test_aehrl_ui_serves_on_the_given_port_and_stops_with_its_process_group(tmp_path, mlflow_store):
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    ui = subprocess.Popen([sys.executable, "-m", "aehrl_core.cli", "ui", "--port", str(port),
                           "--tracking-uri", mlflow_store()], cwd=tmp_path,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        line = ui.stdout.readline()  # printed once the server answers (or an error, and the ui exits)
        assert f"at {url}/#/experiments/" in line, line + ui.stdout.read() if ui.poll() is not None else line
        assert answers(url)
        # the page it prints is the runs of the project's experiment (made if the store had none), not MLflow's
        # home page (its GenAI welcome page)
        page = line.split(" at ")[1].split()[0]
        experiment = get(url, "/api/2.0/mlflow/experiments/get-by-name", experiment_name="aehrl")["experiment"]
        assert page == f"{url}/#/experiments/{experiment['experiment_id']}/runs"
        charts = ui.stdout.readline()  # and the chart view of the evaluation runs (tests/cli/test_experiment_cli.py)
        assert charts.split(": ", 1)[1].strip() == charts_url(url, experiment["experiment_id"]), charts
        assert {t["key"]: t["value"] for t in experiment["tags"]}["mlflow.experimentKind"] == "custom_model_development"
        with urllib.request.urlopen(page.partition("#")[0], timeout=30) as reply:  # the UI's page itself
            assert reply.status == 200 and b"<html" in reply.read().lower()
    finally:
        if ui.poll() is None:
            os.killpg(ui.pid, signal.SIGTERM)
        try:
            ui.wait(timeout=40)
        except subprocess.TimeoutExpired:
            os.killpg(ui.pid, signal.SIGKILL)
            ui.wait(timeout=10)
        ui.stdout.close()
    orphans = _servers_on(port)
    for pid in orphans:  # never leave one behind, even when the test fails
        os.killpg(pid, signal.SIGTERM)
    assert ui.returncode == 0
    assert not orphans, "the MLflow server (its own session) outlived aehrl ui"
    assert not answers(url)
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # our own closed connections may linger
        s.bind(("127.0.0.1", port))  # nobody listens on the port any more
        s.listen()


def test_mlflow_telemetry_is_off_so_nothing_phones_home():
    """MLflow's telemetry thread fetches a config over the network and races os.environ (see tracking.py)."""
    # MLflow itself switches telemetry off under pytest or CI; take those markers away so it would be on
    markers = ("MLFLOW_DISABLE_TELEMETRY", "DO_NOT_TRACK", "PYTEST_CURRENT_TEST", "CI", "GITHUB_ACTIONS", "GITLAB_CI",
               "JENKINS_URL", "BUILDKITE", "CIRCLECI", "TRAVIS", "TF_BUILD")
    env = {k: v for k, v in os.environ.items() if k not in markers}
    code = ("import aehrl_core.tracking, mlflow, os; from mlflow.telemetry.client import get_telemetry_client; "
            "print(get_telemetry_client(), os.environ['MLFLOW_DISABLE_TELEMETRY'])")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["None", "true"]
