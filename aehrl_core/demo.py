"""``make demo``: the paper's experiment on setting (a) or ``--scenario``, small enough for a 2-core laptop.

1. train AeHRL4, its ablations AtHRL4 and HRL4 and the AtRL baseline, each on the same budget
   (see docs/demo.md for the numbers and the machine they were measured on);
2. evaluate them beside RA, greedy and local_search@8000 on 100 unseen evaluation contexts, and
   AeHRL4 with search in the loop (``+aug8+samples4+polish1000``: an eighth of the search's budget);
3. print the comparison table (Welch t-tests, stars) and write the pictures, the pareto one too.

Everything lands in ``demo/``, under names that carry the setting, and in the MLflow store
``sqlite:///mlflow.db`` (see ``aehrl ui``).
Interrupt it at any time: running it again resumes training from the last checkpoints and
evaluation from the last finished context; finished models are not trained again, nor a finished
evaluation (of the same models, contenders and contexts) run again.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

import aehrl_core as ae
from aehrl_core.errors import AehrlError, ArgumentError
from aehrl_core.evaluate import plots
from aehrl_core.evaluate.compare import compare
from aehrl_core.evaluate.runner import evaluate, machine
from aehrl_core.train import checkpoint as ck
from aehrl_core.train.run import parse_overrides

#: (hierarchy, PPO iterations) trained in this order, every model on the same budget (the models are
#: compared, not one trained to the end: ``aehrl train aehrl4`` alone runs 40, 20 of them the warm start)
MODELS = (("aehrl4", 40), ("athrl4", 40), ("hrl4", 40), ("atrl", 40))
BASELINES = ("random", "greedy", "local_search")
SEARCH_BUDGET = 8000  #: local search's simulator calls per plan
#: the first model's test-time contender: 8 copies x 4 plans, then local search for an eighth of its budget
#: (issue 13's bar: local search's score in an eighth of its time)
HYBRID = "+aug8+samples4+polish{calls}"
EPISODES = 100
SCENARIO = "setting_a"  #: the paper's setting (a); ``--scenario setting_a_30min`` gives it a deadline


def _train(name: str, iterations: int, out: Path, scenario: str, seed: int, quiet: bool, overrides: dict) -> Path:
    run_dir = out / "runs" / ae.load_scenario(scenario).name / name
    if (run_dir / ck.STATE).is_file():
        state = ck.load_tensors(run_dir / ck.STATE)
        done = int(state["trainer"]["iteration"])
        if done >= iterations and json.loads(state["run"]).get("best"):
            print(f"  {name}: already trained ({done} iterations) in {run_dir}")
            return run_dir
        print(f"  {name}: resuming at iteration {done}")
        ae.train_model(resume=run_dir, iterations=iterations, progress=not quiet)  # with its own settings
    else:
        shutil.rmtree(run_dir, ignore_errors=True)  # a run killed before its first checkpoint has nothing to keep
        ae.train_model(name, scenario, iterations=iterations, seed=seed, out=run_dir, progress=not quiet,
                       overrides=overrides)
    return run_dir


def _evaluated_before(path: Path, checkpoints: list[str], baselines: list[str], args: argparse.Namespace
                      ) -> dict | None:
    """The report at ``path`` when it holds exactly these contenders on these contexts and every model's
    weights are older than it (a model trained further since has to be evaluated again); else None."""
    if not path.is_file():
        return None
    report = json.loads(path.read_text(encoding="utf-8"))
    wanted = [(c, None, 0) for c in checkpoints] + [(checkpoints[0], None, _hybrid_calls(args))] + \
        [(b.partition("@")[0], int(b.partition("@")[2] or 0) or None, 0) for b in baselines]
    if (report.get("episodes"), report.get("seed")) != (args.episodes, args.seed) or \
            [(c["source"], c["budget"], c.get("polish", 0)) for c in report.get("contenders", [])] != wanted:
        return None
    written = path.stat().st_mtime_ns
    if any((Path(c) / ck.WEIGHTS).stat().st_mtime_ns > written for c in checkpoints):
        return None
    return {**report, "path": str(path)}


def _hybrid_calls(args: argparse.Namespace) -> int:
    """The hybrid's local-search simulations: an eighth of ``--search-budget``."""
    return max(1, args.search_budget // 8)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aehrl_core.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo", help="output folder (default: demo/)")
    parser.add_argument("--scenario", default=SCENARIO, metavar="SETTING",
                        help=f"scenario name or file to train and evaluate on (default: {SCENARIO})")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=EPISODES)
    parser.add_argument("--scale", type=float, default=1.0, help="multiply every training budget (e.g. 0.1 to try it)")
    parser.add_argument("--iterations", type=int, metavar="N",
                        help="PPO iterations of every model (default: 40 each, times --scale)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                        help="override a trainer setting of every model, as aehrl train --set does "
                             "(e.g. --set batch_contexts=16); a resumed run keeps its own")
    parser.add_argument("--search-budget", type=int, default=SEARCH_BUDGET, metavar="CALLS",
                        help=f"local search's simulator calls per plan (default: {SEARCH_BUDGET})")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    try:
        return _run(args)
    except AehrlError as exc:
        print(f"demo: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ndemo: interrupted; run it again to resume where it stopped", file=sys.stderr)
        return 130


def _run(args: argparse.Namespace) -> int:
    for flag, value in (("--iterations", args.iterations), ("--search-budget", args.search_budget)):
        if value is not None and value < 1:
            raise ArgumentError(f"{flag} must be at least 1, got {value}")
    overrides = parse_overrides(args.set)
    out = Path(args.out)
    # the paper's comparison: every network trained by PPO alone on the same budget (the bundled hierarchies'
    # warm start would take the demo far past its time); with --set imitation.iterations=N its teacher plans,
    # which depend on the setting and seed and not on the model, are searched once for all four
    if not any(key == "imitation" or key.startswith("imitation.") for key in overrides):
        overrides["imitation.iterations"] = 0
    overrides.setdefault("imitation.cache", str(out / "teacher"))
    setting = ae.load_scenario(args.scenario).name  # a bad name stops here, before any training
    start = time.time()
    info = machine()
    print(f"aehrl demo on {info['cpus']} CPU(s), {info['processor']}, load average {info['load_average']}")
    print(f"1/3 training on {setting} (MLflow store: {os.environ.get('MLFLOW_TRACKING_URI', 'sqlite:///mlflow.db')})")
    checkpoints = []
    for name, iterations in MODELS:
        t0 = time.time()
        budget = args.iterations or max(1, round(iterations * args.scale))
        checkpoints.append(str(_train(name, budget, out, args.scenario, args.seed, args.quiet, overrides)))
        print(f"  {name}: {time.time() - t0:.0f} s")
    baselines = [f"{b}@{args.search_budget}" if b == "local_search" else b for b in BASELINES]
    path = out / f"evaluation-{setting}.json"
    report = _evaluated_before(path, checkpoints, baselines, args)
    if report is not None:
        print(f"2/3 already evaluated on {args.episodes} unseen contexts of {setting}: {path} (delete it to "
              "evaluate again)")
    else:
        print(f"2/3 evaluating on {args.episodes} unseen contexts of {setting}")
        hybrid = checkpoints[0] + HYBRID.format(calls=_hybrid_calls(args))
        report = evaluate([*checkpoints, hybrid, *baselines], args.scenario, episodes=args.episodes, seed=args.seed,
                          out=path, progress=not args.quiet)
    print("3/3 comparison")
    folder = out / f"comparison-{setting}"
    done = compare([report["path"]], folder)[setting]
    print()
    print(done["markdown"])
    pictures = _pictures(out, checkpoints[0], setting, args.seed)
    print(f"files: {', '.join(done['files'])}")
    print(f"pictures: {', '.join(str(p) for p in pictures)}")
    print(f"training curves: {out}/runs/{setting}/*/curve.png; MLflow UI: `aehrl ui` (runs tagged "
          f"aehrl.setting={setting})")
    print(f"demo finished in {(time.time() - start) / 60:.1f} min")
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
