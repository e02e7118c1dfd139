"""Evaluation runs in MLflow: one top-level run per contender, learned or baseline.

Never nested under the training run (``mlflow.parentRunId``): the UI collapses child runs, and its
charts leave out what is collapsed, so the learned models would vanish from the ``eval/aps`` chart
that sets them beside the baselines. The link to the training run is the ``aehrl.train_run_id`` tag.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from aehrl_core.domain.scenario import Scenario
from aehrl_core.domain.streams import plan_seed
from aehrl_core.evaluate import plots
from aehrl_core.tracking import (TAG_CONTENDER, TAG_EPISODES, TAG_EVAL_SEED, TAG_KIND, TAG_MODEL, TAG_SETTING,
                                 TAG_TRAIN_RUN_ID, TAG_TRAIN_SETTING, Tracker)


def log_evaluation(report: dict[str, Any], path: Path, scenario: Scenario, tracking_uri: str | None,
                   pictures: bool = True) -> list[str]:
    """Log every contender of ``report`` as an evaluation run; returns their run ids."""
    tracker = Tracker(tracking_uri)
    ids = []
    for entry in report["contenders"]:
        tags = {TAG_KIND: "evaluation", TAG_MODEL: entry["label"], TAG_SETTING: report["setting"],
                TAG_EVAL_SEED: str(report["seed"]), TAG_EPISODES: str(report["episodes"]),
                TAG_CONTENDER: entry["kind"]}
        if entry.get("train_run_id"):
            tags[TAG_TRAIN_RUN_ID] = entry["train_run_id"]
        if entry.get("setting") and entry["kind"] == "learned":
            tags[TAG_TRAIN_SETTING] = entry["setting"]
        run_id = tracker.start(f"eval {entry['label']} {report['setting']}", tags)
        status = "FAILED"
        try:
            tracker.log_params({"source": entry["source"], "budget": entry.get("budget"), "samples": entry["samples"],
                                "episodes": report["episodes"], "seed": report["seed"], "setting": report["setting"]})
            tracker.log_metrics([(0, {f"eval/{k}": v for k, v in entry["summary"].items()})])
            tracker.log_artifact(path)
            if pictures:
                with tempfile.TemporaryDirectory() as tmp:
                    for picture in _pictures(entry, report, scenario, Path(tmp)):
                        tracker.log_artifact(picture, "pictures")
            status = "FINISHED"
        finally:
            tracker.end(status)
        ids.append(run_id)
    return ids


def _pictures(entry: dict[str, Any], report: dict[str, Any], scenario: Scenario, tmp: Path) -> list[Path]:
    """The first evaluation context's timeline and map under this contender's plan, and its attention."""
    context = scenario.context("evaluation", report["seed"], 0)
    if entry["kind"] == "learned":
        from aehrl_core.assign import load_policy  # defers torch: only a learned contender's pictures need it

        policy = load_policy(entry["source"], scenario=scenario)
        plan = policy.assign(context, samples=entry["samples"], seed=report["seed"])
    else:
        plan = scenario.plugins.baselines.get(entry["source"])(scenario, context, seed=plan_seed(report["seed"], 0),
                                                               budget=entry.get("budget"))
    out = []
    stem = "".join(ch if ch.isalnum() else "_" for ch in entry["label"])
    result = scenario.simulate(context, plan)
    out.append(plots.timeline(context, result, tmp / f"{stem}-timeline.png").path)
    out.append(plots.mission_map(context, result, tmp / f"{stem}-map.png").path)
    if entry["kind"] == "learned":
        att = policy.attention(context)
        if att:
            option = list(att)[-1]
            out.append(plots.attention_map(context, att, option, tmp / f"{stem}-attention.png").path)
    return out
