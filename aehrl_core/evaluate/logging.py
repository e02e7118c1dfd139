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
from aehrl_core.pictures.attention import attention_map
from aehrl_core.pictures.mission import mission_map, timeline
from aehrl_core.planning.decoding import Decoding
from aehrl_core.signals import deferred_interrupts
from aehrl_core.tracking import (TAG_CONTENDER, TAG_EPISODES, TAG_EVAL_SEED, TAG_EVALUATION_ID, TAG_KIND, TAG_MODEL,
                                 TAG_SETTING, TAG_TRAIN_RUN_ID, TAG_TRAIN_SETTING, Tracker)


def log_evaluation(report: dict[str, Any], path: Path, scenario: Scenario, tracking_uri: str | None,
                   pictures: bool = True) -> list[str]:
    """Log every contender of ``report`` as an evaluation run; returns their run ids.

    Logging again the same evaluation (its ``evaluation_id``: it was stopped part-way) keeps what is done: a
    contender's FINISHED run is kept as it is, one left RUNNING, FAILED or KILLED is resumed and ended FINISHED,
    so every contender has exactly one run."""
    tracker = Tracker(tracking_uri)
    evaluation_id = report.get("evaluation_id")
    earlier = _earlier_runs(tracker, evaluation_id)
    ids = []
    for entry in report["contenders"]:
        tags = {TAG_KIND: "evaluation", TAG_MODEL: entry["label"], TAG_SETTING: report["setting"],
                TAG_EVAL_SEED: str(report["seed"]), TAG_EPISODES: str(report["episodes"]),
                TAG_CONTENDER: entry["kind"]}
        if evaluation_id:
            tags[TAG_EVALUATION_ID] = evaluation_id
        if entry.get("train_run_id"):
            tags[TAG_TRAIN_RUN_ID] = entry["train_run_id"]
        if entry.get("setting") and entry["kind"] == "learned":
            tags[TAG_TRAIN_SETTING] = entry["setting"]
        runs = earlier.get(entry["label"], [])
        for extra in runs[1:]:  # two runs of one contender (a stop between creating and recording one)
            tracker.delete_run(extra.info.run_id)
        if runs and runs[0].info.status == "FINISHED":
            ids.append(runs[0].info.run_id)
            continue
        with deferred_interrupts():  # a run created is a run this evaluation's id finds again
            if runs:
                run_id = runs[0].info.run_id
                tracker.resume(run_id)
            else:
                run_id = tracker.start(f"eval {entry['label']} {report['setting']}", tags)
        status = "FAILED"
        try:
            tracker.log_params({"source": entry["source"], "budget": entry.get("budget"), "samples": entry["samples"],
                                "episodes": report["episodes"], "seed": report["seed"], "setting": report["setting"]})
            if not tracker.logged_steps("eval/aps"):
                tracker.log_metrics([(0, {f"eval/{k}": v for k, v in entry["summary"].items()})])
            tracker.log_artifact(path)
            if pictures:
                with tempfile.TemporaryDirectory() as tmp:
                    for picture in _pictures(entry, report, scenario, Path(tmp)):
                        tracker.log_artifact(picture, "pictures")
            status = "FINISHED"
        except KeyboardInterrupt:
            status = "KILLED"
            raise
        finally:
            with deferred_interrupts():
                tracker.end(status)
        ids.append(run_id)
    return ids


def _earlier_runs(tracker: Tracker, evaluation_id: str | None) -> dict[str, list]:
    """The runs an earlier, stopped logging of this evaluation made, by contender label (FINISHED first)."""
    if not evaluation_id:
        return {}
    runs: dict[str, list] = {}
    order = {"FINISHED": 0, "RUNNING": 1, "KILLED": 2, "FAILED": 3}
    for run in tracker.search_runs(f"tags.`{TAG_EVALUATION_ID}` = '{evaluation_id}'"):
        runs.setdefault(run.data.tags.get(TAG_MODEL), []).append(run)
    for found in runs.values():
        found.sort(key=lambda run: (order.get(run.info.status, 4), run.info.start_time))
    return runs


def _pictures(entry: dict[str, Any], report: dict[str, Any], scenario: Scenario, tmp: Path) -> list[Path]:
    """The first evaluation context's timeline and map under this contender's plan, and its attention."""
    context = scenario.context("evaluation", report["seed"], 0)
    if entry["kind"] == "learned":
        from aehrl_core.planning.assign import load_policy  # defers torch: only a learned contender's pictures need it

        policy = load_policy(entry["source"], scenario=scenario)
        plan = policy.assign(context, Decoding.from_fields(entry), seed=report["seed"])
    else:
        plan = scenario.plugins.baselines.get(entry["source"])(scenario, context, seed=plan_seed(report["seed"], 0),
                                                               budget=entry.get("budget"))
    out = []
    stem = "".join(ch if ch.isalnum() else "_" for ch in entry["label"])
    result = scenario.simulate(context, plan)
    out.append(timeline(context, result, tmp / f"{stem}-timeline.png").path)
    out.append(mission_map(context, result, tmp / f"{stem}-map.png").path)
    if entry["kind"] == "learned":
        att = policy.attention(context)
        if att:
            option = list(att)[-1]
            out.append(attention_map(context, att, option, tmp / f"{stem}-attention.png").path)
    return out
