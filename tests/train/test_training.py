"""Training runs: determinism, checkpoints, kill-and-resume with MLflow, tampered files, assign."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import torch

import aehrl_core as ae
from aehrl_core.errors import AehrlError, CheckpointError, ConfigError
from helpers import EXAMPLES, ROOT, assert_one_line_error, run_cli

TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
        "validate_every": 2, "workers": 0, "threads": 1}
TINY_ARGS = [a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]
CONTEXT = EXAMPLES / "03-setting-a-random-plan.context.json"
TIMED = ("time/", "throughput/")


def _metrics(out):
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    return [{k: v for k, v in row.items() if not k.startswith(TIMED)} for row in rows]


@pytest.mark.slow  # ~35 s on the 2-core machine
def test_same_seed_same_losses_and_plan(tmp_path):
    runs = [ae.train_model("aehrl4", "setting_a", iterations=3, seed=5, out=tmp_path / f"r{n}", tracking=False,
                           overrides=TINY, progress=False) for n in range(2)]
    assert _metrics(runs[0].out) == _metrics(runs[1].out)
    assert len(_metrics(runs[0].out)) == 3
    plans = [ae.load_policy(r.out).assign(CONTEXT) for r in runs]
    assert plans[0] == plans[1]
    other = ae.train_model("aehrl4", "setting_a", iterations=3, seed=6, out=tmp_path / "r2", tracking=False,
                           overrides=TINY, progress=False)
    assert _metrics(other.out) != _metrics(runs[0].out)


def test_workers_score_like_the_main_process(tmp_path):
    a = ae.train_model("hrl2", "setting_a", iterations=2, seed=1, out=tmp_path / "a", tracking=False,
                       overrides=TINY, progress=False)
    b = ae.train_model("hrl2", "setting_a", iterations=2, seed=1, out=tmp_path / "b", tracking=False,
                       overrides={**TINY, "workers": 2}, progress=False)
    assert _metrics(a.out) == _metrics(b.out)


def test_checkpoint_is_self_describing_and_loads_weights_only(tmp_path):
    result = ae.train_model("atrl", "setting_a", iterations=2, seed=0, out=tmp_path / "m", tracking=False,
                            overrides=TINY, progress=False)
    meta = (result.out / "model.yaml").read_text()
    for key in ("format: aehrl-checkpoint/1", "model: AtRL", "setting: setting_a", "torch:", "hierarchy:",
                "scenario:", "trainer:"):
        assert key in meta
    assert isinstance(torch.load(result.out / "model.pt", weights_only=True), dict)
    policy = ae.load_policy(result.out)
    plan = policy.assign(CONTEXT, samples=3)
    assert len(plan.assignments) == 50
    c_context = ae.load_scenario("setting_c").context("evaluation", 0, 0)
    assert len(policy.assign(c_context).assignments) == 200  # same weights, 20 humans / 24 robots / 200 POIs


class _Payload:
    def __reduce__(self):
        return (os.system, (f"touch {os.environ['AEHRL_PWNED']}",))


def test_tampered_checkpoint_fails_safely(tmp_path, monkeypatch):
    result = ae.train_model("hrl2", "setting_a", iterations=2, seed=0, out=tmp_path / "m", tracking=False,
                            overrides=TINY, progress=False)
    marker = tmp_path / "pwned"
    monkeypatch.setenv("AEHRL_PWNED", str(marker))
    torch.save({"weights": _Payload()}, result.out / "model.pt")
    with pytest.raises(CheckpointError, match="refused to load"):
        ae.load_policy(result.out)
    proc = run_cli("assign", result.out, CONTEXT, env={"AEHRL_PWNED": str(marker)})
    assert_one_line_error(proc, "model.pt", "not a plain weights file")
    assert not marker.exists()


@pytest.mark.slow  # ~46 s on the 2-core machine
def test_train_refuses_bad_input_and_overwriting(tmp_path):
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "lr=-1", "--out", tmp_path / "x", "--no-tracking"),
                          "--set", "lr")
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "lrr=1", "--out", tmp_path / "x", "--no-tracking"),
                          "lrr", "unknown key")
    assert_one_line_error(run_cli("train", "aehrl9", "--out", tmp_path / "x", "--no-tracking"), "no such file")
    assert_one_line_error(run_cli("train", "aehrl4", "--tracking-uri", str(tmp_path / "mlruns"), "--out",
                                  tmp_path / "x"), "file store is not supported")
    assert not (tmp_path / "x").exists()
    done = ae.train_model("hrl2", "setting_a", iterations=2, out=tmp_path / "done", tracking=False, overrides=TINY,
                          progress=False)
    before = (done.out / "model.pt").read_bytes()
    assert_one_line_error(run_cli("train", "hrl2", "--out", done.out, "--no-tracking"), "--resume")
    assert (done.out / "model.pt").read_bytes() == before
    with pytest.raises(ConfigError):
        ae.train_model("aehrl4", overrides={"samples_per_context": 1}, tracking=False, out=tmp_path / "y")
    with pytest.raises(AehrlError):
        ae.load_policy(tmp_path / "nowhere")


def _mlflow_history(uri, run_id, key):
    from mlflow.tracking import MlflowClient

    return MlflowClient(uri).get_metric_history(run_id, key)


@pytest.mark.slow  # 60-90 s each on the 2-core machine
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_killed_run_resumes_and_logs_every_iteration_once(tmp_path, how):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    out = tmp_path / "run"
    args = [sys.executable, "-m", "aehrl_core.cli", "train", "hrl2", "--iterations", "12", "--out", str(out),
            "--tracking-uri", uri, "--quiet", *TINY_ARGS]
    proc = subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline:  # wait for a checkpoint past the first one, then kill mid-run
        if (out / "metrics.jsonl").exists() and len((out / "metrics.jsonl").read_text().splitlines()) >= 4:
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail(f"no checkpoint in time: {proc.communicate()}")
    time.sleep(0.5)
    proc.send_signal(how)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0 and "Traceback" not in err
    run_id = (out / "model.yaml").read_text().split("run_id: ")[1].split()[0]
    from mlflow.tracking import MlflowClient

    status = MlflowClient(uri).get_run(run_id).info.status
    assert status == ("KILLED" if how == signal.SIGTERM else "RUNNING")
    logged_before = len(_mlflow_history(uri, run_id, "train/score_mean"))
    assert 4 <= logged_before < 12
    resumed = run_cli("train", "--resume", out, "--tracking-uri", uri, "--quiet", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    history = _mlflow_history(uri, run_id, "train/score_mean")
    assert sorted(m.step for m in history) == list(range(12))
    assert MlflowClient(uri).get_run(run_id).info.status == "FINISHED"
    assert len((out / "metrics.jsonl").read_text().splitlines()) == 12
    artifacts = {a.path for a in MlflowClient(uri).list_artifacts(run_id)}
    assert {"model", "curve.png"} <= artifacts
