"""Training runs: determinism, checkpoints, kill-and-resume with MLflow, tampered files, assign."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import pytest
import torch

import aehrl_core as ae
from aehrl_core.errors import AehrlError, CheckpointError, ConfigError
from aehrl_core.planning.decoding import Decoding
from aehrl_core.train import checkpoint as ck
from helpers import AEHRL, EXAMPLES, GATE_PLUGIN, ROOT, assert_one_line_error, run_cli, run_process, with_gate_plugin

TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
        "validate_every": 2, "workers": 0, "threads": 1,
        "imitation.iterations": 0}  # the PPO path (the bundled hierarchies warm-start first)
TINY_ARGS = [a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]
CONTEXT = EXAMPLES / "03-setting-a-random-plan.context.json"
TIMED = ("time/", "throughput/")


def _metrics(out):
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    return [{k: v for k, v in row.items() if not k.startswith(TIMED)} for row in rows]


@pytest.mark.slow(seconds=14)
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
    plan = policy.assign(CONTEXT, Decoding(samples=3))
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
    proc = run_process("assign", result.out, CONTEXT, env={"AEHRL_PWNED": str(marker)})
    assert_one_line_error(proc, "model.pt", "not a plain weights file")
    assert not marker.exists()


def test_train_refuses_bad_input_and_overwriting(tmp_path, one_torch_thread):
    # in process: what the aehrl command runs, without paying torch's import five times
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "lr=-1", "--out", tmp_path / "x",
                                  "--no-tracking"), "--set", "lr")
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "lrr=1", "--out", tmp_path / "x",
                                  "--no-tracking"), "lrr", "unknown key")
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "imitation.budgt=1", "--out", tmp_path / "x",
                                  "--no-tracking"), "imitation.budgt", "unknown key")
    assert_one_line_error(run_cli("train", "aehrl4", "--set", "lr.x=1", "--out", tmp_path / "x",
                                  "--no-tracking"), "lr", "valid number")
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


GATED_HRL2 = ROOT / "tests" / "data" / "sweep" / "gated" / "hrl2.yaml"  # hrl2 trained by the gated test trainer
KILL_AT, KILL_TOTAL = 4, 8  # the killed run stops after its second checkpoint (validate_every 2) of eight iterations


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, one_torch_thread):
    """The run the killed one must equal: the same file, seed and settings, trained through in one go."""
    from aehrl_core.plugins import default_plugins

    out = tmp_path_factory.mktemp("uninterrupted") / "run"
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(GATE_PLUGIN))
        mp.delenv("AEHRL_TEST_GATE", raising=False)  # no gate folder: plain PPO
        default_plugins.cache_clear()
        try:
            ae.train_model(GATED_HRL2, "setting_a", iterations=KILL_TOTAL, seed=3, out=out, tracking=False,
                           overrides={**TINY, "gate_at": KILL_AT}, progress=False)
        finally:
            default_plugins.cache_clear()
    return out


def _mlflow_metrics(uri, run_id) -> dict[str, dict[int, float]]:
    """Every metric of a run: ``{key: {step: value}}``, the whole history of each."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    return {key: {m.step: m.value for m in client.get_metric_history(run_id, key)}
            for key in client.get_run(run_id).data.metrics}


@pytest.mark.slow(seconds=23)
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_killed_run_resumes_and_logs_what_an_uninterrupted_run_logs(tmp_path, how, mlflow_store, uninterrupted,
                                                                    gated_trainer):
    from mlflow.tracking import MlflowClient

    uri, out, gate = mlflow_store(), tmp_path / "run", tmp_path / "gate"
    gate.mkdir()
    args = [*AEHRL, "train", GATED_HRL2, "--iterations", KILL_TOTAL, "--seed", 3, "--out", out, "--tracking-uri", uri,
            "--quiet", *TINY_ARGS, "--set", f"gate_at={KILL_AT}"]
    env = {**os.environ, "AEHRL_TEST_GATE": str(gate), "PYTHONPATH": with_gate_plugin()}
    proc = subprocess.Popen([str(a) for a in args], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while not (gate / "reached").exists():  # KILL_AT iterations done and checkpointed; the next one waits
        if proc.poll() is not None or time.time() > deadline:
            proc.kill()
            pytest.fail(f"the run never reached its gate: {proc.communicate()}")
        time.sleep(0.05)
    proc.send_signal(how)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0 and "Traceback" not in err
    run_id = ck.load_meta(out)["tracking"]["run_id"]
    client = MlflowClient(uri)
    assert client.get_run(run_id).info.status == ("KILLED" if how == signal.SIGTERM else "RUNNING")
    assert sorted(_mlflow_metrics(uri, run_id)["train/score_mean"]) == list(range(KILL_AT))

    resumed = run_cli("train", "--resume", out, "--tracking-uri", uri, "--quiet")  # no gate here
    assert resumed.returncode == 0, resumed.stderr
    assert client.get_run(run_id).info.status == "FINISHED"
    expected = _metrics(uninterrupted)
    assert len(expected) == KILL_TOTAL
    assert _metrics(out) == expected  # every value of every step: weights, optimiser and RNG states resumed
    logged = {k: v for k, v in _mlflow_metrics(uri, run_id).items() if not k.startswith(TIMED)}
    for key in {k for row in expected for k in row if k != "iteration"}:
        assert logged.pop(key) == {row["iteration"]: row[key] for row in expected if key in row}, key
    best = ck.load_meta(uninterrupted)["validation"]
    assert logged == {f"best/{k.split('/', 1)[1]}": {best["iteration"]: v} for k, v in best.items() if "/" in k}
    weights = [torch.load(d / ck.WEIGHTS, weights_only=True) for d in (out, uninterrupted)]
    assert weights[0].keys() == weights[1].keys()
    assert all(torch.equal(weights[0][k], weights[1][k]) for k in weights[0])
    artifacts = {a.path for a in client.list_artifacts(run_id)}
    assert {"model", "curve.png"} <= artifacts
