"""Training a whole-plan model (docs/model.md §6.7): references come from the simulator workers once per context of
the pool, the run is seeded end to end, a resumed run continues it exactly, and what comes back decodes in
``aehrl assign`` with its passes reported."""

from __future__ import annotations

import json

import torch

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from helpers import TINY, WP_SMALL, run_cli

POOL = {**TINY, "context_pool": 3, "batch_contexts": 2, "samples_per_context": 3, "minibatch": 64}


def _train(tmp_path, name, iterations, **kw):
    return ae.train_model(load_hierarchy(WP_SMALL), "setting_a", iterations=iterations, seed=0, out=tmp_path / name, tracking=False,
                          overrides=POOL, progress=False, **kw).out


def _metrics(run):
    return [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]


def test_a_whole_plan_run_is_seeded_resumable_and_measured_against_its_reference(tmp_path):
    whole = _train(tmp_path, "whole", 3)
    rows = _metrics(whole)
    assert [r["iteration"] for r in rows] == [0, 1, 2]
    assert all(0.5 < r["train/vs_reference"] < 1.5 for r in rows)
    assert all("val/reference_score_mean" in r for r in rows)
    assert rows[0]["val/changed_vs_reference"] == 0.0  # greedy, it still plans what its reference plans
    assert all(0.0 < r["train/changed_vs_reference"] < 0.5 for r in rows)  # a share of the sampled decisions
    part = _train(tmp_path, "part", 2)
    resumed = ae.train_model(iterations=3, tracking=False, overrides=POOL, progress=False, resume=part).out
    want, got = torch.load(whole / "model.pt", weights_only=True), torch.load(resumed / "model.pt", weights_only=True)
    assert all(torch.equal(want[k], got[k]) for k in want)
    assert [r["train/score_mean"] for r in _metrics(resumed)] == [r["train/score_mean"] for r in rows]


def test_assign_reports_each_pass(tmp_path):
    run = _train(tmp_path, "cli", 1)
    context = tmp_path / "context.json"
    ae.dump_data(ae.load_scenario("setting_a").context("evaluation", 0, 0).model_dump(mode="json"), context)
    proc = run_cli("assign", run, context, "--passes", "3", "--samples", "2", "--out", tmp_path / "plan.json")
    assert proc.returncode == 0, proc.stderr
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith("greedy (reference): ") and "pass 1: " in line and "pass 3: " in line
    bad = run_cli("assign", run, context, "--passes", "0")
    assert bad.returncode == 2 and "--passes must be at least 1" in bad.stderr
