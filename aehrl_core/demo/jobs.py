"""The demo's jobs: each model's training and evaluation, the baselines' and the shipped planners' evaluations, and
what of them is done already (a finished training, a finished evaluation of the same contenders and contexts).

A job is steps that one worker runs one after another (:mod:`aehrl_core.demo.worker`); the jobs start in
:data:`ORDER`, longest first.
"""

from __future__ import annotations

import argparse
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from aehrl_core.demo.worker import Step
from aehrl_core.planning.decoding import ContenderName
from aehrl_core.tracking import TAG_EVALUATION_ID, TAG_MODEL, Tracker
from aehrl_core.train import checkpoint as ck

#: the paper's four models, (hierarchy, PPO iterations), each on the same budget (the models are compared,
#: not one trained to the end); their times at one thread beside another job: docs/demo.md
MODELS = (("aehrl4", 12), ("athrl4", 12), ("hrl4", 12), ("atrl", 12))
#: the lead planner (the README's model, docs/training.md "Whole-plan options"), (hierarchy, iterations): the
#: iterations whose training loop takes as long as the paper's models' loops take on average (docs/demo.md)
LEAD: tuple[str, int] | None = ("wp1", 110)
#: the scenario plugin's trained planners (``aehrl plugins``), evaluated beside the models the demo trains
SHIPPED = ("wp1",)
BASELINES = ("random", "greedy", "local_search")
LABELS = {"aehrl4": "AeHRL4", "athrl4": "AtHRL4", "hrl4": "HRL4", "atrl": "AtRL", "wp1": "WP1"}
#: every job's process: one core (torch on one thread, the simulator in the job's own process)
ONE_CORE = {"threads": 1, "workers": 0}
#: the jobs that start first, longest first (the others follow as workers come free): docs/demo.md has their times
ORDER = ("aehrl4", "athrl4", "baselines", "wp1", "hrl4", "atrl")


@dataclass
class Job:
    """A model's training and evaluation, or the baselines' evaluation: steps run one after another in a worker."""

    label: str
    steps: list[Step]
    note: str = ""  #: what was skipped (already trained, already evaluated)
    times: dict[str, float] = field(default_factory=dict)


def label(name: str) -> str:
    """A bundled hierarchy's model name (its file's ``name:``), as the table prints it."""
    return LABELS.get(name, name)


def _train_step(name: str, iterations: int, run_dir: Path, args: argparse.Namespace, overrides: dict,
                tracker: Tracker) -> tuple[Step | None, str]:
    """The training of a model: none where it is finished (every iteration, its artifacts, its MLflow run ended
    FINISHED), a resume where it was stopped short of that, a new one where it never reached a checkpoint."""
    if (run_dir / ck.STATE).is_file():
        run = ck.load_state(run_dir / ck.STATE).run
        done = run.iterations
        if done >= iterations and run.finished and tracker.status(run.run_id) == "FINISHED":
            return None, f"already trained ({done} iterations)"
        return ("train", {"resume": str(run_dir), "iterations": iterations, "progress": False}), \
            f"resumed at iteration {done}"
    shutil.rmtree(run_dir, ignore_errors=True)  # a run killed before its first checkpoint has nothing to keep
    return ("train", {"hierarchy": name, "scenario": args.scenario, "iterations": iterations, "seed": args.seed,
                      "out": str(run_dir), "overrides": overrides, "progress": False}), ""


def _evaluated(path: Path, specs: list[str], args: argparse.Namespace, tracker: Tracker,
               sources: list[str] | None = None) -> bool:
    """Whether the report at ``path`` holds exactly these contenders on these contexts, every model's weights
    are older than it (a model trained further since has to be evaluated again), and each contender's MLflow
    run is FINISHED."""
    if not path.is_file():
        return False
    report = json.loads(path.read_text(encoding="utf-8"))
    named = [ContenderName.parse(given) for given in specs]
    wanted = [(source or name.name, name.budget) for name, source in zip(named, sources or [None] * len(specs))]
    if (report.get("episodes"), report.get("seed")) != (args.episodes, args.seed) or \
            [(c["source"], c["budget"]) for c in report.get("contenders", [])] != wanted:
        return False
    written = path.stat().st_mtime_ns
    if any((Path(given) / ck.WEIGHTS).stat().st_mtime_ns > written for given in specs
           if (Path(given) / ck.WEIGHTS).is_file()):
        return False
    runs = tracker.search_runs(f"tags.`{TAG_EVALUATION_ID}` = '{report.get('evaluation_id')}'")
    return sorted(r.data.tags.get(TAG_MODEL, "") for r in runs if r.info.status == "FINISHED") == \
        sorted(c["label"] for c in report["contenders"])


def _evaluate_step(specs: list[str], path: Path, args: argparse.Namespace) -> Step:
    return ("evaluate", {"specs": specs, "scenario": args.scenario, "episodes": args.episodes, "seed": args.seed,
                         "out": str(path), "workers": 0, "progress": False})


def plan_jobs(args: argparse.Namespace, setting: str, overrides: dict, tracker: Tracker,
              shipped: dict[str, Path] | None = None) -> tuple[list[Job], list[str], list[Path]]:
    """The jobs, in the order they start (:data:`ORDER`); the models' run folders; every evaluation report.
    ``shipped``: the planners to evaluate beside them, name -> folder."""
    shipped = shipped or {}
    out = Path(args.out)
    jobs, runs, reports = {}, [], []
    for name, iterations in [*MODELS, *([LEAD] if LEAD else [])]:
        budget = args.iterations or max(1, round(iterations * args.scale))
        run_dir = out / "runs" / setting / name
        report = out / "evaluations" / f"{setting}-{name}.json"
        runs.append(str(run_dir))
        reports.append(report)
        train, note = _train_step(name, budget, run_dir, args, overrides, tracker)
        steps = [train] if train else []
        if train or not _evaluated(report, [str(run_dir)], args, tracker):
            steps.append(_evaluate_step([str(run_dir)], report, args))
        else:
            note += ", already evaluated"
        jobs[name] = Job(label(name), steps, note)
    baselines = [f"{b}@{args.search_budget}" if b == "local_search" else b for b in BASELINES]
    report = out / "evaluations" / f"{setting}-baselines.json"
    reports.append(report)
    done = _evaluated(report, baselines, args, tracker)
    jobs["baselines"] = Job("baselines (" + ", ".join(baselines).replace("random", "RA") + ")",
                            [] if done else [_evaluate_step(baselines, report, args)],
                            "already evaluated" if done else "")
    for name in shipped:  # trained already: an evaluation alone, its one pass and the search it guides
        report = out / "evaluations" / f"{setting}-shipped-{name}.json"
        reports.append(report)
        specs = [name, f"{name}+search@{args.search_budget}"]  # the search at local search's budget
        done = _evaluated(report, specs, args, tracker, [str(shipped[name])] * len(specs))
        jobs[f"shipped-{name}"] = Job(f"{name} (shipped)", [] if done else [_evaluate_step(specs, report, args)],
                                      "already evaluated" if done else "")
    first = [jobs.pop(name) for name in ORDER if name in jobs]
    return first + list(jobs.values()), runs, reports
