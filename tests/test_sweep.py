"""``aehrl sweep``: the grid on Ray, one MLflow store written concurrently, failing cells (kill-and-rerun:
test_sweep_kill.py)."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from aehrl_core.config.sweep import load_sweep, plan_cells
from aehrl_core.errors import AehrlError, ConfigError
from helpers import ROOT, assert_one_line_error, metric_steps, run_cli, sweep_runs

SMOKE = ROOT / "experiments" / "smoke.yaml"
DATA = ROOT / "tests" / "data" / "sweep"


# --- the sweep file ------------------------------------------------------------------------------------

def test_experiment_files_are_sweeps_and_paper_is_the_full_grid(tmp_path):
    from aehrl_core.validate import validate_file

    for path in sorted((ROOT / "experiments").glob("*.yaml")):
        assert validate_file(path) == "sweep"
    config, base = load_sweep(ROOT / "experiments" / "paper.yaml")
    cells = plan_cells(config, base=base, out=tmp_path)
    models = {"aehrl4", "aehrl3", "aehrl2", "athrl4", "athrl3", "athrl2", "hrl4", "hrl3", "hrl2", "atrl"}
    assert {c.id.split("-")[0] for c in cells if c.kind == "train"} == models
    assert {c.setting for c in cells} == {"setting_a", "setting_b", "setting_c"}
    assert len(config.grid.seeds) >= 2 and config.evaluation.episodes == 500
    assert sorted(c.id for c in cells if c.kind == "baseline") == sorted(
        f"{b}-{s}" for b in ("random", "greedy", "local_search@8000") for s in ("setting_a", "setting_b", "setting_c"))
    assert len(cells) == 10 * 3 * len(config.grid.seeds) + 9
    assert all(c.trainer["workers"] == 0 and c.trainer["threads"] == 1 for c in cells if c.kind == "train")
    assert len({c.out for c in cells}) == len(cells)  # every cell has its own fixed folder
    assert all(c.pictures for c in cells)  # evaluation.pictures defaults to true


GOOD = """name: s
grid:
  hierarchies: [hrl2]
  scenarios: [setting_a]
  seeds: [0]
evaluation: {episodes: 5, baselines: [random]}
"""


@pytest.mark.parametrize("old, new, where, message", [
    ("evaluation:", "retry: 2\nevaluation:", "6:1 retry", "did you mean 'retries'?"),
    ("seeds: [0]", "seeds: [0, 1, 0]", "5:17 grid.seeds[2]", "listed twice"),
    ("[hrl2]", "[hrl2, aehrl5]", "3:23 grid.hierarchies[1]", "did you mean 'aehrl4'?"),
    ("[setting_a]", "[setting_q]", "4:15 grid.scenarios[0]", "no scenario file"),
    ("[random]", "[random, local_serch@10]", "6:47 evaluation.baselines[1]", "local_search"),
    ("evaluation:", "trainer: {workers: 2}\nevaluation:", "6:20 trainer.workers", "workers must be 0"),
    ("evaluation:", "trainer: {lr: -1}\nevaluation:", "6:15 trainer.lr", "greater than 0"),
    ("{episodes: 5,", "{episodes: 1,", "6:24 evaluation.episodes", "greater than or equal to 2"),
    ("{episodes: 5,", "{episodes: 5, pictures: maybe,", "6:37 evaluation.pictures", "valid boolean"),
])
def test_bad_sweep_files_point_at_the_line(tmp_path, old, new, where, message):
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(ConfigError) as err:
        load_sweep(path)
    assert f"{path}:{where}" in str(err.value) and message in str(err.value)


def test_sweep_command_errors_in_one_line(tmp_path, monkeypatch):
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace("seeds: [0]", "seeds: [-1]"))
    assert_one_line_error(run_cli("sweep", path), f"{path}:5:11 grid.seeds[0]")
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails: the extra is not installed
    assert_one_line_error(run_cli("sweep", SMOKE), "Ray", "pip install -e '.[ray]'")


# --- comparison: several seeds of one model are pooled ---------------------------------------------------

def _report(path, contenders, episodes=3, seed=0):
    path.write_text(json.dumps({"format": "aehrl-evaluation/1", "setting": "setting_a", "seed": seed,
                                "episodes": episodes, "contenders": contenders}))
    return path


def _contender(label, source, expected, kind="learned"):
    per_context = {m: list(expected) for m in ("expected", "normalised", "sampled", "makespan", "seconds")}
    from aehrl_core.evaluate.report import summarise

    return {"label": label, "kind": kind, "source": source, "budget": None, "samples": 1,
            "summary": summarise(per_context), "per_context": per_context}


def test_compare_pools_seeds_of_one_model(tmp_path):
    from aehrl_core.evaluate.compare import compare, load_reports

    paths = [_report(tmp_path / "s0.json", [_contender("AeHRL2", "cells/s0", [1, 2, 3])]),
             _report(tmp_path / "s1.json", [_contender("AeHRL2", "cells/s1", [4, 5, 6])]),
             _report(tmp_path / "ra.json", [_contender("RA", "random", [0, 1, 0], kind="baseline")])]
    pooled = load_reports(paths)["setting_a"]["contenders"]
    assert pooled["AeHRL2"]["seeds"] == 2 and pooled["RA"]["seeds"] == 1
    assert pooled["AeHRL2"]["per_context"]["expected"] == [1, 2, 3, 4, 5, 6]
    assert pooled["AeHRL2"]["summary"]["aps"] == pytest.approx(3.5)
    md = compare(paths, tmp_path / "out")["setting_a"]["markdown"]
    assert "| model | seeds |" in md and "| AeHRL2 | 2 | 3.5" in md and "| RA | 1 |" in md
    with pytest.raises(AehrlError, match="appears in two reports"):  # the same report twice is no second seed
        load_reports([paths[0], paths[0]])
    with pytest.raises(AehrlError, match="not the same contexts"):
        load_reports([paths[0], _report(tmp_path / "n5.json", [_contender("AeHRL2", "x", [1] * 5)], episodes=5)])


# --- on Ray ----------------------------------------------------------------------------------------------

def _store(_migrated_store, folder: Path) -> str:
    shutil.copy(_migrated_store, folder / "mlflow.db")
    return f"sqlite:///{folder / 'mlflow.db'}"


@pytest.fixture(scope="module")
def served_store(_migrated_store, tmp_path_factory):
    """``(sqlite URI, server URL)``: one SQLite store behind one tracking server, as a sweep sets it up,
    shared by the in-process sweeps (each sweep starting its own costs ~20 s here; the kill test does)."""
    from aehrl_core.tracking import Tracker, start_server, stop_server

    folder = tmp_path_factory.mktemp("served")
    uri = _store(_migrated_store, folder)
    Tracker(uri)  # the experiment, made by a direct client as the sweep does
    server, url = start_server(uri, log=folder / "server.log")
    yield uri, url
    stop_server(server)


@pytest.mark.slow(seconds=58)
def test_smoke_sweep_writes_every_run_once_to_one_sqlite_store(tmp_path, served_store, local_ray):
    from mlflow.tracking import MlflowClient

    from aehrl_core.sweep import sweep

    uri, url = served_store
    smoke = tmp_path / "smoke.yaml"  # the smoke sweep without its pictures (drawn in test_mlflow_server.py)
    smoke.write_text(SMOKE.read_text().replace("\nevaluation:\n", "\nevaluation:\n  pictures: false\n", 1))
    result = sweep(smoke, tracking_uri=url, out=tmp_path / "out", progress=False)
    assert not result.failed, result.failed
    train_cells = [f"{m}-setting_a-s{s}" for m in ("hrl2", "atrl") for s in (0, 1)]
    trains = sweep_runs(uri, "smoke", "train")
    assert sorted(r.data.tags["aehrl.cell"] for r in trains) == sorted(train_cells)  # one each, no duplicate
    for run in trains:
        assert run.info.status == "FINISHED"
        assert metric_steps(uri, run.info.run_id) == [0, 1, 2, 3]  # no lost (or doubled) metrics
    evaluations = sweep_runs(uri, "smoke", "evaluation")
    assert sorted(r.data.tags["aehrl.cell"] for r in evaluations) == sorted(
        train_cells + ["random-setting_a", "greedy-setting_a"])
    assert all(r.info.status == "FINISHED" and "eval/aps" in r.data.metrics for r in evaluations)
    client = MlflowClient(url)
    for run in evaluations:  # evaluation.pictures: false, so the report and nothing else
        assert [a.path for a in client.list_artifacts(run.info.run_id)] == ["evaluation.json"]
    report = (tmp_path / "out" / "compare" / "setting_a" / "comparison.md").read_text()
    for row in ("| HRL2 | 2 |", "| AtRL | 2 |", "| RA | 1 |", "| greedy | 1 |"):
        assert row in report
    curves = tmp_path / "out" / "compare" / "setting_a" / "curves.png"  # the two seeds of each model as a band
    assert curves.read_bytes()[:4] == b"\x89PNG"
    assert str(curves) in json.loads((tmp_path / "out" / "sweep.json").read_text())["comparisons"]["setting_a"]


def test_a_failing_cell_is_reported_and_the_others_finish(tmp_path, served_store, local_ray):
    from aehrl_core.sweep import sweep

    uri, url = served_store
    result = sweep(DATA / "broken-sweep.yaml", tracking_uri=url, out=tmp_path / "out", progress=False)
    broken, good = result.cells["broken-setting_a-s0"], result.cells["hrl2-setting_a-s0"]
    assert broken.status == "failed" and good.status == "finished"
    assert f"{DATA / 'broken.yaml'}:7:21 options[0].encoder.type: unknown encoder 'transformer_xl'" in broken.error
    trace = (tmp_path / "out" / "cells" / broken.cell / "error.txt").read_text()  # the whole remote traceback
    assert "in load_hierarchy" in trace and "\x1b[" not in trace
    assert [r.data.tags["aehrl.cell"] for r in sweep_runs(uri, "broken", "evaluation")] == [good.cell]
    assert "| HRL2 | 1 |" in (tmp_path / "out" / "compare" / "setting_a" / "comparison.md").read_text()
    summary = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert summary["cells"][broken.cell]["error"] == broken.error
