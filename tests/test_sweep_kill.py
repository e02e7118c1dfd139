"""``aehrl sweep`` killed by SIGKILL: nothing it started outlives it, and its re-run skips the finished cells
and resumes the interrupted one (its own file: the longest sweep test runs beside the others under xdist)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import psutil
import pytest

from aehrl_core.guard import running
from aehrl_core.train import checkpoint as ck
from helpers import AEHRL, ROOT, metric_steps, sweep_runs, with_gate_plugin

DATA = ROOT / "tests" / "data" / "sweep"


@pytest.mark.slow(seconds=93)
def test_killed_sweep_leaves_nothing_behind_and_its_rerun_skips_finished_cells(tmp_path, mlflow_store, request):
    from aehrl_core.sweep import sweep

    uri = mlflow_store()
    out = tmp_path / "sweeps" / "kill"
    short, long = out / "cells" / "hrl2-setting_a-s0", out / "cells" / "atrl-setting_a-s0"
    gate = tmp_path / "gate"  # the long cell stops after iteration 4 until gate/open exists (never, here)
    gate.mkdir()
    args = [*AEHRL, "sweep", str(DATA / "kill.yaml"), "--tracking-uri", uri, "--max-concurrent", "2"]
    env = {**os.environ, "MPLBACKEND": "Agg", "AEHRL_TEST_GATE": str(gate), "PYTHONPATH": with_gate_plugin()}
    driver = subprocess.Popen(args, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline:  # one cell finished, the other waits at its gate after 2 checkpoints
        if (out / "reports" / "setting_a" / f"{short.name}.json").exists() and (gate / "reached").exists():
            break
        if driver.poll() is not None:
            pytest.fail(f"the sweep ended before it could be interrupted: {driver.communicate()}")
        time.sleep(0.2)
    else:
        driver.kill()
        pytest.fail(f"no finished cell in time: {driver.communicate()}")
    started = psutil.Process(driver.pid).children(recursive=True)  # Ray's, its workers, the MLflow server, the guard
    assert started
    driver.send_signal(signal.SIGKILL)
    driver.communicate(timeout=60)
    deadline = time.time() + 60
    while running(started) and time.time() < deadline:
        time.sleep(0.5)
    assert not running(started), [" ".join(p.cmdline())[:100] for p in running(started)]

    finished = {r.data.tags["aehrl.cell"]: r.info.run_id for r in sweep_runs(uri, "kill", "evaluation")}
    assert list(finished) == [short.name]
    trained = {r.data.tags["aehrl.cell"]: r.info.run_id for r in sweep_runs(uri, "kill", "train")}
    interrupted_run = ck.load_meta(long / "model")["tracking"]["run_id"]
    assert metric_steps(uri, interrupted_run) == list(range(4))  # logged up to its last checkpoint, no further

    short_report = (out / "reports" / "setting_a" / f"{short.name}.json").read_bytes()
    (gate / "open").touch()
    request.getfixturevalue("gated_trainer")  # this process validates the sweep: it needs the trainer
    request.getfixturevalue("local_ray")  # re-run the same sweep, store and folder (here, on the tests' Ray)
    rerun = sweep(DATA / "kill.yaml", tracking_uri=uri, out=out, progress=False)
    assert not rerun.failed
    summary = json.loads((out / "sweep.json").read_text())["cells"]
    assert summary[short.name]["status"] == "done before" and summary[long.name]["status"] == "finished"
    assert (out / "reports" / "setting_a" / f"{short.name}.json").read_bytes() == short_report  # its numbers kept
    assert {r.data.tags["aehrl.cell"]: r.info.run_id for r in sweep_runs(uri, "kill", "evaluation")
            if r.data.tags["aehrl.cell"] == short.name} == finished  # not evaluated again
    trains = sweep_runs(uri, "kill", "train")
    assert sorted(r.data.tags["aehrl.cell"] for r in trains) == sorted([short.name, long.name])
    assert len(sweep_runs(uri, None, "train")) == 2  # no second training run anywhere in the store
    by_cell = {r.data.tags["aehrl.cell"]: r for r in trains}
    assert by_cell[short.name].info.run_id == trained[short.name]
    assert by_cell[long.name].info.run_id == interrupted_run  # resumed from its checkpoint, the same run
    assert all(r.info.status == "FINISHED" for r in trains)
    assert metric_steps(uri, interrupted_run) == list(range(6))  # every iteration logged exactly once
    report = (out / "compare" / "setting_a" / "comparison.md").read_text()
    assert "| HRL2 | 1 |" in report and "| AtRL | 1 |" in report
