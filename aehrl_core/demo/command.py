"""``make demo``: the paper's experiment on setting (a) or ``--scenario``, in ten minutes on a 2-core laptop.

1. train AeHRL4, its ablations AtHRL4 and HRL4 and the AtRL baseline on one budget, and beside them the
   lead planner WP1 on the same wall-clock budget; evaluate each on 100 unseen contexts as soon as it is
   trained, and RA, greedy, local search (on a budget that fits) and the planner the scenario plugin ships
   trained (``WP1-shipped``) on the same contexts;
2. compare: Welch t-tests, ``comparison.{md,csv,png}`` and the pareto picture; print a table that fits a
   terminal and a plain reading of it;
3. draw AeHRL4's pictures (timeline, route map, attention).

Step 1 is jobs run two at a time by two worker processes, one core each (``--jobs``; aehrl_core/demo_jobs.py):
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
import json
import math
import multiprocessing
import os
import shutil
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import aehrl_core as ae
from aehrl_core import demo_jobs
from aehrl_core.cli.experiment import runs_url
from aehrl_core.errors import AehrlError, ArgumentError
from aehrl_core.evaluate import plots, reading
from aehrl_core.evaluate.compare import compare, load_reports
from aehrl_core.evaluate.runner import machine
from aehrl_core.planning.planners import planner_folder
from aehrl_core.signals import stop_requests
from aehrl_core.tracking import DEFAULT_URI, TAG_EVALUATION_ID, TAG_MODEL, Tracker, resolve_uri
from aehrl_core.train import checkpoint as ck
from aehrl_core.train.run import parse_overrides

#: the paper's four models, (hierarchy, PPO iterations), each on the same budget (the models are compared,
#: not one trained to the end); their times at one thread beside another job: docs/demo.md
MODELS = (("aehrl4", 12), ("athrl4", 12), ("hrl4", 12), ("atrl", 12))
#: the lead planner (the README's model, docs/training.md "Whole-plan options"), (hierarchy, iterations): the
#: iterations whose training loop takes as long as the paper's models' loops take on average (docs/demo.md)
LEAD: tuple[str, int] | None = ("wp1", 110)
#: the scenario plugin's trained planners (``aehrl plugins``), evaluated beside the models the demo trains
SHIPPED = ("wp1",)
SEARCH_BUDGET = 1000  #: local search's simulator calls per plan: its 100 plans take about as long as a training
BASELINES = ("random", "greedy", "local_search")
EPISODES = 100
SCENARIO = "setting_a"  #: the paper's setting (a); ``--scenario setting_a_30min`` gives it a deadline
LABELS = {"aehrl4": "AeHRL4", "athrl4": "AtHRL4", "hrl4": "HRL4", "atrl": "AtRL", "wp1": "WP1"}
JOBS = 2  #: jobs at a time, one core each
#: every job's process: one core (torch on one thread, the simulator in the job's own process)
ONE_CORE = {"threads": 1, "workers": 0}
#: the jobs that start first, longest first (the others follow as workers come free): docs/demo.md has their times
ORDER = ("aehrl4", "athrl4", "baselines", "wp1", "hrl4", "atrl")
STOP_WAIT_S = 60  #: how long an interrupted job may take to save its last iteration
POLL_S = 0.25  #: the longest the demo waits for a job before it looks whether Ctrl-C was pressed


@dataclass
class Job:
    """A model's training and evaluation, or the baselines' evaluation: steps run one after another in a worker."""

    label: str
    steps: list[demo_jobs.Step]
    note: str = ""  #: what was skipped (already trained, already evaluated)
    times: dict[str, float] = field(default_factory=dict)


def _label(name: str) -> str:
    """A bundled hierarchy's model name (its file's ``name:``), as the table prints it."""
    return LABELS.get(name, name)


def _train_step(name: str, iterations: int, run_dir: Path, args: argparse.Namespace, overrides: dict,
                tracker: Tracker) -> tuple[demo_jobs.Step | None, str]:
    """The training of a model: none where it is finished (every iteration, its artifacts, its MLflow run ended
    FINISHED), a resume where it was stopped short of that, a new one where it never reached a checkpoint."""
    if (run_dir / ck.STATE).is_file():
        state = ck.load_tensors(run_dir / ck.STATE)
        done = int(state["trainer"]["iteration"])
        run = json.loads(state["run"])
        if done >= iterations and run.get("finished") and tracker.status(run["run_id"]) == "FINISHED":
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
    wanted = [(source or given.partition("@")[0], int(given.partition("@")[2] or 0) or None)
              for given, source in zip(specs, sources or [None] * len(specs))]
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


def _evaluate_step(specs: list[str], path: Path, args: argparse.Namespace) -> demo_jobs.Step:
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
        jobs[name] = Job(_label(name), steps, note)
    baselines = [f"{b}@{args.search_budget}" if b == "local_search" else b for b in BASELINES]
    report = out / "evaluations" / f"{setting}-baselines.json"
    reports.append(report)
    done = _evaluated(report, baselines, args, tracker)
    jobs["baselines"] = Job("baselines (" + ", ".join(baselines).replace("random", "RA") + ")",
                            [] if done else [_evaluate_step(baselines, report, args)],
                            "already evaluated" if done else "")
    for name in shipped:  # trained already: an evaluation alone
        report = out / "evaluations" / f"{setting}-shipped-{name}.json"
        reports.append(report)
        done = _evaluated(report, [name], args, tracker, [str(shipped[name])])
        jobs[f"shipped-{name}"] = Job(f"{name} (shipped)", [] if done else [_evaluate_step([name], report, args)],
                                      "already evaluated" if done else "")
    first = [jobs.pop(name) for name in ORDER if name in jobs]
    return first + list(jobs.values()), runs, reports


def _log(logs: Path, job: Job) -> Path:
    return logs / f"{job.label.split(' ')[0]}.log"


def run_jobs(jobs: list[Job], slots: int, logs: Path, quiet: bool, stop: threading.Event) -> None:
    """Run the jobs, ``slots`` at a time, in worker processes that live as long as this call (aehrl_core.demo_jobs).

    Ctrl-C or SIGTERM sets ``stop`` (:func:`~aehrl_core.signals.stop_requests`), which this loop looks at between
    waits of at most :data:`POLL_S`: it passes the stop on to the workers once, lets each running job save its
    last iteration or context, and raises :class:`KeyboardInterrupt`. ``quiet``: no line as each job ends (the
    times are printed at the end all the same)."""
    for job in jobs:
        if not job.steps:
            print(f"  {job.label}: {job.note}")
    todo = [job for job in jobs if job.steps]
    if not todo:
        return
    spawn = multiprocessing.get_context("spawn")
    stopping = spawn.Event()  # set once Ctrl-C came: a job the pool had queued already does not start
    pool = ProcessPoolExecutor(min(slots, len(todo)), mp_context=spawn, initializer=demo_jobs.start_worker,
                               initargs=(stopping,))
    running: dict[Future, Job] = {}
    try:
        for job in todo:
            running[pool.submit(demo_jobs.run, job.steps, str(_log(logs, job)))] = job
        pending = set(running)
        while pending and not stop.is_set():
            done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            for future in sorted(done, key=list(running).index):
                _finished(running[future], future, logs, quiet)
        _stopped(stop)
    except BaseException:
        stopping.set()
        _stop(pool, running)
        raise
    pool.shutdown()


def _finished(job: Job, future: Future, logs: Path, quiet: bool) -> None:
    """A job's end: its times, or its error as one line and its log's tail; a job stopped by Ctrl-C stops the demo."""
    try:
        outcome = future.result()
    except Exception as exc:  # noqa: BLE001 -- reported with the job's log, as one line and its tail
        log = _log(logs, job)
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-15:]) if log.is_file() else ""
        raise AehrlError(f"{job.label}: {type(exc).__name__}: {exc}; the end of {log}:\n{tail}") from None
    if outcome.interrupted:
        raise KeyboardInterrupt
    job.times = outcome.times
    if not quiet:
        print(f"  {job.label}: {job.note + '; ' if job.note else ''}"
              + ", ".join(f"{w} {s:.0f} s" for w, s in job.times.items()), flush=True)


def _stop(pool: ProcessPoolExecutor, running: dict[Future, Job]) -> None:
    """Stop each worker once (SIGINT: its job saves its work; a job the pool had queued sees the stop event set
    and does not start), wait for the running jobs, then end the pool: the workers exit on their own, or are
    killed where a job still runs after :data:`STOP_WAIT_S` (a killed worker leaves its semaphores for Python's
    resource tracker to warn about)."""
    for future in running:
        future.cancel()
    for worker in multiprocessing.active_children():
        try:
            os.kill(worker.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    _, late = wait([f for f in running if not f.cancelled()], timeout=STOP_WAIT_S)
    if late:
        for worker in multiprocessing.active_children():
            worker.kill()
    pool.shutdown(wait=True, cancel_futures=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aehrl_core.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo", help="output folder (default: demo/)")
    parser.add_argument("--scenario", default=SCENARIO, metavar="SETTING",
                        help=f"scenario name or file to train and evaluate on (default: {SCENARIO})")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=EPISODES)
    parser.add_argument("--scale", type=float, default=1.0, help="multiply every training budget (e.g. 0.1 to try it)")
    parser.add_argument("--iterations", type=int, metavar="N",
                        help=f"PPO iterations of every model (default: {MODELS[0][1]} each for the paper's models, "
                             f"{LEAD[1] if LEAD else 0} for the lead planner, times --scale)")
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
            _stopped(stop)
            return code
    except AehrlError as exc:
        print(f"demo: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ndemo: interrupted; run it again to resume where it stopped", file=sys.stderr)
        return 130


def _stopped(stop: threading.Event) -> None:
    if stop.is_set():
        raise KeyboardInterrupt


def _run(args: argparse.Namespace, stop: threading.Event) -> int:
    start = time.time()
    for flag, value, least in (("--iterations", args.iterations, 1), ("--search-budget", args.search_budget, 1),
                               ("--jobs", args.jobs, 1), ("--episodes", args.episodes, 2)):
        if value is not None and value < least:
            why = " (standard deviations and t-tests need two contexts)" if flag == "--episodes" else ""
            raise ArgumentError(f"{flag} must be at least {least}, got {value}{why}")
    if not (math.isfinite(args.scale) and args.scale > 0):
        raise ArgumentError(f"--scale must be a positive number, got {args.scale:g}")
    overrides = {**ONE_CORE, **parse_overrides(args.set)}
    out = Path(args.out)
    # the paper's comparison: every network trained by PPO alone on the same budget (the bundled hierarchies'
    # warm start would take the demo far past its time); with --set imitation.iterations=N its teacher plans,
    # which depend on the setting and seed and not on the model, are searched once for all four
    if not any(key == "imitation" or key.startswith("imitation.") for key in overrides):
        overrides["imitation.iterations"] = 0
    overrides.setdefault("imitation.cache", str(out / "teacher"))
    scenario = ae.load_scenario(args.scenario)  # a bad name stops here, before any training
    setting = scenario.name
    shipped = {name: planner_folder(name, scenario.plugins.planners) for name in SHIPPED
               if name in scenario.plugins.planners}
    uri = resolve_uri(None)
    info = machine()
    print(f"aehrl demo on {info['cpus']} CPU(s), {info['processor']}, load average {info['load_average']}")
    phases: list[tuple[str, float]] = []
    t0 = time.time()
    tracker = Tracker(uri)  # made here, once: two jobs at once would both migrate a new store
    experiment = tracker.experiment_id
    phases.append(("MLflow store ready", time.time() - t0))
    print(f"1/3 training and evaluating on {setting}, {args.jobs} jobs at a time (one core each; their output: "
          f"{out / 'logs'}/)")
    jobs, runs, reports = plan_jobs(args, setting, overrides, tracker, shipped)
    t0 = time.time()
    _stopped(stop)
    run_jobs(jobs, args.jobs, out / "logs", args.quiet, stop)
    phases.append((f"training and evaluation, {args.jobs} at a time", time.time() - t0))
    print("2/3 comparison")
    t0 = time.time()
    folder = out / f"comparison-{setting}"
    compare([str(p) for p in reports], folder)
    contenders = load_reports([str(p) for p in reports])[setting]["contenders"]
    phases.append(("comparison (tests, table, charts)", time.time() - t0))
    _stopped(stop)
    lead = _label(LEAD[0]) if LEAD else reading.PAPER
    print()
    print(reading.table(contenders, lead=lead, setting=setting))
    print(reading.planning_times(contenders))
    print()
    print(reading.wrapped(reading.reading(contenders, lead=lead)))
    print()
    print("3/3 pictures")
    t0 = time.time()
    pictures = _pictures(out, runs[0], setting, args.seed)
    phases.append(("pictures", time.time() - t0))
    _stopped(stop)
    print(f"full table:      {folder / 'comparison.md'} (and .csv)")
    print(f"charts:          {folder / 'comparison.png'}, {folder / 'pareto.png'}")
    print(f"pictures:        {pictures[0].parent}/: {', '.join(p.name for p in pictures)}")
    print(f"training curves: {out}/runs/{setting}/*/curve.png")
    if LEAD:
        print(f"{lead} on its full budget: docs/training.md, section \"Whole-plan options\"")
    command = "aehrl ui" if uri == DEFAULT_URI or os.environ.get("MLFLOW_TRACKING_URI") else \
        f"aehrl ui --tracking-uri {uri}"
    print(f"MLflow store:    {uri}; to browse its runs: `{command}` (serves "
          f"{runs_url('http://127.0.0.1:5000', experiment)})")
    print("where the time went (wall clock):")
    for job in jobs:
        if job.steps:
            print(f"  {job.label}: " + ", ".join(f"{w} {s:.0f} s" for w, s in job.times.items()))
    for name, seconds in phases:
        print(f"  {name}: {seconds:.0f} s")
    total = time.time() - start
    print(f"demo finished in {total:.0f} s ({total / 60:.1f} min)")
    return 0


def _pictures(out: Path, checkpoint: str, setting: str, seed: int) -> list[Path]:
    folder = out / "pictures"
    folder.mkdir(parents=True, exist_ok=True)
    policy = ae.load_policy(checkpoint)
    context = policy.scenario.context("evaluation", seed, 0)
    result = policy.scenario.simulate(context, policy.assign(context))
    title = f"AeHRL4, {setting}, evaluation context 0"
    made = [plots.timeline(context, result, folder / f"aehrl4-{setting}-timeline.png", title=title).path,
            plots.mission_map(context, result, folder / f"aehrl4-{setting}-map.png", title=title).path]
    attention = policy.attention(context)
    made.append(plots.attention_map(context, attention, list(attention)[-1],
                                    folder / f"aehrl4-{setting}-attention.png").path)
    return made


if __name__ == "__main__":
    sys.exit(main())
