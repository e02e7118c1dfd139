"""``make demo``: the paper's experiment on setting (a) or ``--scenario``, in ten minutes on a 2-core laptop.

1. train AeHRL4, its ablations AtHRL4 and HRL4 and the AtRL baseline on one budget, and beside them the
   lead planner WP1 on the same wall-clock budget; evaluate each on 100 unseen contexts as soon as it is
   trained, and RA, greedy, local search (on a budget that fits) and the planner the scenario plugin ships
   trained (``WP1-shipped``) on the same contexts;
2. compare: Welch t-tests, ``comparison.{md,csv,png}`` and the pareto picture; print a table that fits a
   terminal and a plain reading of it;
3. draw AeHRL4's pictures (timeline, route map, attention).

Step 1 is jobs run two at a time by two worker processes, one core each (``--jobs``; aehrl_core/demo/worker.py):
a model's job trains it then evaluates its run, the baselines' job evaluates the three; their output goes to
``demo/logs/``. docs/demo.md has the budgets, the times and the machine they were measured on.
Everything lands in ``demo/``, under names that carry the setting, and in the MLflow store
(``sqlite:///mlflow.db`` unless ``$MLFLOW_TRACKING_URI`` says otherwise; ``aehrl ui`` opens it).
Interrupt it at any time: running it again resumes each training from its last finished iteration and
each evaluation from its last finished context; finished models are not trained again, nor a finished
evaluation (of the same contenders and contexts) run again.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import aehrl_core as ae
from aehrl_core.cli.experiment import runs_url
from aehrl_core.demo import jobs
from aehrl_core.demo.pool import run_jobs, stopped
from aehrl_core.errors import AehrlError, ArgumentError
from aehrl_core.evaluate import reading
from aehrl_core.evaluate.compare import compare, load_reports
from aehrl_core.evaluate.report import machine
from aehrl_core.pictures.attention import attention_map
from aehrl_core.pictures.mission import mission_map, timeline
from aehrl_core.planning.planners import planner_folder
from aehrl_core.signals import stop_requests
from aehrl_core.tracking import DEFAULT_URI, Tracker, resolve_uri
from aehrl_core.train.run import parse_overrides

SEARCH_BUDGET = 1000  #: local search's simulator calls per plan: its 100 plans take about as long as a training
EPISODES = 100
SCENARIO = "setting_a"  #: the paper's setting (a); ``--scenario setting_a_30min`` gives it a deadline
JOBS = 2  #: jobs at a time, one core each


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aehrl_core.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo", help="output folder (default: demo/)")
    parser.add_argument("--scenario", default=SCENARIO, metavar="SETTING",
                        help=f"scenario name or file to train and evaluate on (default: {SCENARIO})")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=EPISODES)
    parser.add_argument("--scale", type=float, default=1.0, help="multiply every training budget (e.g. 0.1 to try it)")
    parser.add_argument("--iterations", type=int, metavar="N",
                        help=f"PPO iterations of every model (default: {jobs.MODELS[0][1]} each for the paper's "
                             f"models, {jobs.LEAD[1] if jobs.LEAD else 0} for the lead planner, times --scale)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                        help="override a trainer setting of every model, as aehrl train --set does "
                             "(e.g. --set batch_contexts=16); a resumed run keeps its own")
    parser.add_argument("--search-budget", type=int, default=SEARCH_BUDGET, metavar="CALLS",
                        help=f"local search's simulator calls per plan (default: {SEARCH_BUDGET})")
    parser.add_argument("--jobs", type=int, default=JOBS, metavar="N",
                        help=f"trainings and evaluations at a time, one core each (default: {JOBS})")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    try:
        with stop_requests() as stop:  # Ctrl-C and SIGTERM recorded, looked at between steps: never lost
            code = _run(args, stop)
            stopped(stop)
            return code
    except AehrlError as exc:
        print(f"demo: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ndemo: interrupted; run it again to resume where it stopped", file=sys.stderr)
        return 130


def _run(args: argparse.Namespace, stop: threading.Event) -> int:
    start = time.time()
    overrides = _settings(args)
    scenario = ae.load_scenario(args.scenario)  # a bad name stops here, before any training
    setting = scenario.name
    shipped = {name: planner_folder(name, scenario.plugins.planners) for name in jobs.SHIPPED
               if name in scenario.plugins.planners}
    uri = resolve_uri(None)
    info = machine()
    print(f"aehrl demo on {info['cpus']} CPU(s), {info['processor']}, load average {info['load_average']}")
    phases: list[tuple[str, float]] = []
    with _timed(phases, "MLflow store ready"):
        tracker = Tracker(uri)  # made here, once: two jobs at once would both migrate a new store
        experiment = tracker.experiment_id
    out = Path(args.out)
    print(f"1/3 training and evaluating on {setting}, {args.jobs} jobs at a time (one core each; their output: "
          f"{out / 'logs'}/)")
    planned, runs, reports = jobs.plan_jobs(args, setting, overrides, tracker, shipped)
    with _timed(phases, f"training and evaluation, {args.jobs} at a time"):
        stopped(stop)
        run_jobs(planned, args.jobs, out / "logs", args.quiet, stop)
    print("2/3 comparison")
    with _timed(phases, "comparison (tests, table, charts)"):
        folder = out / f"comparison-{setting}"
        contenders = _compare(reports, folder, setting)
    stopped(stop)
    lead = _print_reading(contenders, setting)
    print("3/3 pictures")
    with _timed(phases, "pictures"):
        pictures = _pictures(out, runs[0], setting, args.seed)
    stopped(stop)
    _print_where(out, setting, folder, pictures, lead, uri, experiment)
    _print_times(planned, phases, time.time() - start)
    return 0


def _settings(args: argparse.Namespace) -> dict:
    """The trainer overrides of every model, once the options are checked (one line for a bad one)."""
    for flag, value, least in (("--iterations", args.iterations, 1), ("--search-budget", args.search_budget, 1),
                               ("--jobs", args.jobs, 1), ("--episodes", args.episodes, 2)):
        if value is not None and value < least:
            why = " (standard deviations and t-tests need two contexts)" if flag == "--episodes" else ""
            raise ArgumentError(f"{flag} must be at least {least}, got {value}{why}")
    if not (math.isfinite(args.scale) and args.scale > 0):
        raise ArgumentError(f"--scale must be a positive number, got {args.scale:g}")
    overrides = {**jobs.ONE_CORE, **parse_overrides(args.set)}
    # the paper's comparison: every network trained by PPO alone on the same budget (the bundled hierarchies'
    # warm start would take the demo far past its time); with --set imitation.iterations=N its teacher plans,
    # which depend on the setting and seed and not on the model, are searched once for all four
    if not any(key == "imitation" or key.startswith("imitation.") for key in overrides):
        overrides["imitation.iterations"] = 0
    overrides.setdefault("imitation.cache", str(Path(args.out) / "teacher"))
    return overrides


@contextmanager
def _timed(phases: list[tuple[str, float]], name: str) -> Iterator[None]:
    """The block's wall time appended to ``phases`` as ``name`` (nothing where it raised)."""
    t0 = time.time()
    yield
    phases.append((name, time.time() - t0))


def _compare(reports: list[Path], folder: Path, setting: str) -> list:
    """The comparison's files in ``folder``, and the setting's contenders pooled from the reports."""
    compare([str(p) for p in reports], folder)
    return load_reports([str(p) for p in reports])[setting]["contenders"]


def _print_reading(contenders, setting: str) -> str:
    """The table, the planning times and the reading of it; returns the lead's label."""
    lead = jobs.label(jobs.LEAD[0]) if jobs.LEAD else reading.PAPER
    print()
    print(reading.table(contenders, lead=lead, setting=setting))
    print(reading.planning_times(contenders))
    print()
    print(reading.wrapped(reading.reading(contenders, lead=lead)))
    print()
    return lead


def _print_where(out: Path, setting: str, folder: Path, pictures: list[Path], lead: str, uri: str,
                 experiment: str) -> None:
    """Where the demo's files and runs are."""
    print(f"full table:      {folder / 'comparison.md'} (and .csv)")
    print(f"charts:          {folder / 'comparison.png'}, {folder / 'pareto.png'}")
    print(f"pictures:        {pictures[0].parent}/: {', '.join(p.name for p in pictures)}")
    print(f"training curves: {out}/runs/{setting}/*/curve.png")
    if jobs.LEAD:
        print(f"{lead} on its full budget: docs/training.md, section \"Whole-plan options\"")
    command = "aehrl ui" if uri == DEFAULT_URI or os.environ.get("MLFLOW_TRACKING_URI") else \
        f"aehrl ui --tracking-uri {uri}"
    print(f"MLflow store:    {uri}; to browse its runs: `{command}` (serves "
          f"{runs_url('http://127.0.0.1:5000', experiment)})")


def _print_times(planned: list[jobs.Job], phases: list[tuple[str, float]], total: float) -> None:
    """Where the time went: each job's steps, each phase, the whole."""
    print("where the time went (wall clock):")
    for job in planned:
        if job.steps:
            print(f"  {job.label}: " + ", ".join(f"{w} {s:.0f} s" for w, s in job.times.items()))
    for name, seconds in phases:
        print(f"  {name}: {seconds:.0f} s")
    print(f"demo finished in {total:.0f} s ({total / 60:.1f} min)")


def _pictures(out: Path, checkpoint: str, setting: str, seed: int) -> list[Path]:
    """The first model's timeline, route map and attention on evaluation context 0, in ``out/pictures/``."""
    folder = out / "pictures"
    folder.mkdir(parents=True, exist_ok=True)
    policy = ae.load_policy(checkpoint)
    context = policy.scenario.context("evaluation", seed, 0)
    result = policy.scenario.simulate(context, policy.assign(context))
    title = f"AeHRL4, {setting}, evaluation context 0"
    made = [timeline(context, result, folder / f"aehrl4-{setting}-timeline.png", title=title).path,
            mission_map(context, result, folder / f"aehrl4-{setting}-map.png", title=title).path]
    attention = policy.attention(context)
    made.append(attention_map(context, attention, list(attention)[-1],
                                    folder / f"aehrl4-{setting}-attention.png").path)
    return made
