"""``make demo`` end to end on a tiny budget, read back from its MLflow store; Ctrl-C once, then its resume.

The first run is ``python -m aehrl_core.demo`` in a process of its own, given SIGINT (what Ctrl-C sends it) while
an evaluation is half done; the resume and the run after it are ``demo.main`` in this process. Each runs in a
folder of its own with the demo's default store ``sqlite:///mlflow.db`` there (a copy of the pre-migrated one).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aehrl_core.demo import command as demo
from aehrl_core.demo import jobs
from aehrl_core.config.bundled import known_names
from aehrl_core.evaluate import reading
from aehrl_core.evaluate.compare import load_reports
from aehrl_core.train import checkpoint as ck
from helpers import sweep_runs
from reading_claims import disagreements

# one core per job as the demo has it; 4 contexts in the lead planner's pool (its 768 reference plans take 12 s)
TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
        "validate_every": 1, "context_pool": 4}
ITERATIONS, EPISODES, BUDGET = 2, 2, 300
SMALL = ["--iterations", str(ITERATIONS), "--episodes", str(EPISODES), "--search-budget", str(BUDGET), "--quiet",
         *[a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]]
MODELS = {"aehrl4": "AeHRL4", "athrl4": "AtHRL4", "hrl4": "HRL4", "atrl": "AtRL", "wp1": "WP1"}
BASELINES = ["RA", "greedy", f"local_search@{BUDGET}"]
SHIPPED = "WP1-shipped"  #: the planner the surveillance plugin ships trained
#: its contenders: its one pass and the search it guides at local search's budget
SHIPPED_CONTENDERS = [SHIPPED, f"{SHIPPED}+search@{BUDGET}"]


def _part_rows(out: Path) -> set[tuple]:
    """Every finished context in the evaluations' ``.parts`` files: (label key, index, expected score, seconds)."""
    rows = [(path.stem, json.loads(line)) for path in out.glob("evaluations/*.parts/*.jsonl")
            for line in path.read_text().splitlines()]
    return {(r["index"], r["expected"], r["seconds"]) for _, r in rows}


def _report_rows(out: Path) -> set[tuple]:
    return {(n, c["per_context"]["expected"][n], c["per_context"]["seconds"][n])
            for path in out.glob("evaluations/*.json")
            for c in json.loads(path.read_text())["contenders"] for n in range(EPISODES)}


def _printed_table_and_reading(printed: str) -> tuple[str, str]:
    """The table (its header and rows) and the reading, as the demo printed them: the table, a paragraph of
    planning times, the reading."""
    lines = printed.splitlines()
    first = next(n for n, line in enumerate(lines) if line.startswith("| model |"))
    last = max(n for n, line in enumerate(lines) if line.startswith("| "))
    after = "\n".join(lines[last + 1:lines.index("3/3 pictures")]).strip().split("\n\n")
    assert after[0].startswith("planning time per plan (ms, this run): ") and len(after) == 2
    return "\n".join(lines[first:last + 1]), after[1]


def _interrupted_in_an_evaluation(tmp_path: Path, out: Path) -> subprocess.CompletedProcess:
    """``python -m aehrl_core.demo`` given SIGINT once an evaluation has finished a context (before its report)."""
    proc = subprocess.Popen([sys.executable, "-m", "aehrl_core.demo", *SMALL], cwd=tmp_path, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.time() + 240
        while not any(p.stat().st_size for p in out.glob("evaluations/*.parts/*.jsonl")):
            assert proc.poll() is None and time.time() < deadline, "the demo ended before an evaluation began"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGINT)  # Ctrl-C: the demo passes it on to its jobs
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


@pytest.mark.slow(seconds=90)
def test_demo_interrupted_resumes_and_a_finished_demo_redoes_nothing(tmp_path, monkeypatch, capsys, mlflow_store):
    from mlflow.tracking import MlflowClient

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)  # the demo's default: sqlite:///mlflow.db here
    uri = mlflow_store(tmp_path)
    out = tmp_path / "demo"
    stopped = _interrupted_in_an_evaluation(tmp_path, out)
    assert stopped.returncode == 130, stopped.stdout + stopped.stderr
    assert "interrupted; run it again to resume" in stopped.stderr
    assert not (out / "comparison-setting_a").exists()
    # what was finished when the signal came: an evaluation's parts, and the reports of any that ended before it
    # (on 2 contexts one can end, and log, between the first context written and the signal reaching its job)
    finished = _part_rows(out) | _report_rows(out)
    assert finished

    assert demo.main(SMALL) == 0
    printed = capsys.readouterr().out
    assert "1/3 training and evaluating on setting_a, 2 jobs at a time" in printed
    reports = sorted(out.glob("evaluations/*.json"))
    assert [p.name for p in reports] == [f"setting_a-{name}.json" for name in sorted([*MODELS, "baselines",
                                                                                       "shipped-wp1"])]
    assert finished <= _report_rows(out)  # finished contexts kept as they were: not planned (nor timed) again
    contenders = load_reports(reports)["setting_a"]["contenders"]
    assert sorted(contenders) == sorted([*MODELS.values(), *BASELINES, *SHIPPED_CONTENDERS])  # the plugin's
    for label in contenders:
        assert f"| {label} |" in printed
    table, paragraph = _printed_table_and_reading(printed)
    assert table == reading.table(contenders, lead="WP1", setting="setting_a").strip().split("\n", 3)[3]
    assert disagreements(table, paragraph, contenders) == []
    assert max(len(line) for line in printed.splitlines()) <= reading.WIDTH
    for picture in ("pictures/aehrl4-setting_a-timeline.png", "pictures/aehrl4-setting_a-map.png",
                    "pictures/aehrl4-setting_a-attention.png", "comparison-setting_a/pareto.png"):
        assert (out / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "demo/comparison-setting_a/pareto.png" in printed and "docs/training.md" in printed
    experiment = MlflowClient(uri).get_experiment_by_name("aehrl").experiment_id
    assert f"`aehrl ui` (serves http://127.0.0.1:5000/#/experiments/{experiment}/runs)" in printed
    assert "where the time went" in printed and "demo finished in" in printed

    # the store: one finished training run per model, every iteration's metrics once; one evaluation run per contender
    client = MlflowClient(uri)
    trains = {r.data.tags["aehrl.model"]: r for r in sweep_runs(uri, None, "train")}
    assert sorted(trains) == sorted(MODELS.values())
    for name, label in MODELS.items():
        run = trains[label]
        assert run.info.status == "FINISHED" and run.data.tags["aehrl.setting"] == "setting_a"
        folder = out / "runs" / "setting_a" / name
        jsonl = [json.loads(line) for line in (folder / "metrics.jsonl").read_text().splitlines()]
        history = client.get_metric_history(run.info.run_id, "train/score_mean")
        assert sorted(m.step for m in history) == list(range(ITERATIONS))
        assert {m.step: m.value for m in history} == {row["iteration"]: row["train/score_mean"] for row in jsonl}
        trainer = ck.load_meta(folder)["trainer"]
        assert (trainer["threads"], trainer["workers"]) == (1, 0)  # one core a job
    evaluations = {r.data.tags["aehrl.model"]: r for r in sweep_runs(uri, None, "evaluation")}
    assert sorted(evaluations) == sorted(contenders)
    for label, contender in contenders.items():
        run = evaluations[label]
        assert run.info.status == "FINISHED" and run.data.tags["aehrl.episodes"] == str(EPISODES)
        assert run.data.metrics["eval/aps"] == pytest.approx(contender["summary"]["aps"], abs=1e-9)
        if label in SHIPPED_CONTENDERS:  # trained elsewhere: its training run is in another store
            assert "aehrl.train_run_id" not in run.data.tags
        elif contender["kind"] == "learned":
            assert run.data.tags["aehrl.train_run_id"] == trains[label].info.run_id

    before = {p: p.read_bytes() for p in reports}
    assert demo.main(SMALL) == 0  # finished: nothing trained, evaluated or logged again
    printed = capsys.readouterr().out
    assert printed.count("already trained") == len(MODELS) and printed.count("already evaluated") == len(MODELS) + 2
    assert {p: p.read_bytes() for p in reports} == before
    assert len(sweep_runs(uri, None, "train")) == len(MODELS)
    assert len(sweep_runs(uri, None, "evaluation")) == len(contenders)


@pytest.mark.parametrize("args, message", [
    (["--iterations", "0"], "demo: --iterations must be at least 1, got 0"),
    (["--search-budget", "-5"], "demo: --search-budget must be at least 1, got -5"),
    (["--jobs", "0"], "demo: --jobs must be at least 1, got 0"),
    (["--episodes", "1"], "demo: --episodes must be at least 2, got 1 (standard deviations and t-tests need two "
                          "contexts)"),
    (["--scale", "0"], "demo: --scale must be a positive number, got 0"),
    (["--scale", "-0.5"], "demo: --scale must be a positive number, got -0.5"),
    (["--scale", "nan"], "demo: --scale must be a positive number, got nan"),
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


@pytest.mark.slow(seconds=40)
def test_demo_on_another_setting_trains_evaluates_and_names_its_files_by_it(tmp_path, monkeypatch, capsys,
                                                                          mlflow_store):
    monkeypatch.chdir(tmp_path)
    uri = mlflow_store(tmp_path)
    # by its absolute URI: MLflow keeps the store of the relative default open per process (the test above's)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    monkeypatch.setattr(jobs, "MODELS", (("aehrl4", ITERATIONS),))  # one model is enough to follow the setting
    monkeypatch.setattr(jobs, "LEAD", None)
    out = tmp_path / "demo"
    assert demo.main([*SMALL, "--scenario", "setting_a_30min", "--jobs", "1"]) == 0
    printed = capsys.readouterr().out
    assert "1/3 training and evaluating on setting_a_30min, 1 jobs at a time" in printed
    assert "`aehrl ui` (serves" in printed  # the store is $MLFLOW_TRACKING_URI, which aehrl ui reads too
    report = json.loads((out / "evaluations" / "setting_a_30min-aehrl4.json").read_text())
    assert report["setting"] == "setting_a_30min" and report["scenario"]["deadline_s"] == 1800
    baselines = json.loads((out / "evaluations" / "setting_a_30min-baselines.json").read_text())
    assert [c["label"] for c in report["contenders"] + baselines["contenders"]] == ["AeHRL4", *BASELINES]
    assert (out / "comparison-setting_a_30min" / "pareto.png").is_file()
    state = json.loads((out / "runs" / "setting_a_30min" / "aehrl4" / "metrics.jsonl").read_text().splitlines()[-1])
    assert state["iteration"] == ITERATIONS - 1
    assert (out / "comparison-setting_a_30min" / "comparison.md").read_text().count("setting_a_30min") >= 1
    for picture in ("timeline", "map", "attention"):
        assert (out / "pictures" / f"aehrl4-setting_a_30min-{picture}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "runs" / "setting_a").exists() and not list(out.glob("evaluations/setting_a-*"))
    runs = sweep_runs(uri, None, "train") + sweep_runs(uri, None, "evaluation")
    assert {r.data.tags["aehrl.setting"] for r in runs} == {"setting_a_30min"}


def test_a_job_the_pool_hands_over_after_ctrl_c_does_not_start(tmp_path, monkeypatch):
    import multiprocessing

    from aehrl_core.demo import worker

    stopping = multiprocessing.get_context("spawn").Event()
    monkeypatch.setattr(worker, "_stopping", stopping)  # as start_worker sets it in each worker
    stopping.set()
    outcome = worker.run([("train", {"hierarchy": "no such model"})], str(tmp_path / "job.log"))
    assert outcome.interrupted and outcome.times == {} and not (tmp_path / "job.log").exists()
