"""``make demo``: the paper's experiment on setting (a), small enough for a 2-core laptop.

1. train AeHRL4, its ablations AtHRL4 and HRL4 and the AtRL baseline, each on the same budget
   (see docs/demo.md for the numbers and the machine they were measured on);
2. evaluate them beside RA, greedy and local_search@8000 on 100 unseen evaluation contexts;
3. print the comparison table (Welch t-tests, stars) and write the pictures.

Everything lands in ``demo/`` and in the MLflow store ``sqlite:///mlflow.db`` (see ``aehrl ui``).
Interrupt it at any time: running it again resumes training from the last checkpoints and
evaluation from the last finished context.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

#: (hierarchy, PPO iterations) trained in this order, every model on the same budget (the models are
#: compared, not one trained to the end: ``aehrl train aehrl4`` alone runs 120 iterations, ~15 min)
MODELS = (("aehrl4", 40), ("athrl4", 40), ("hrl4", 40), ("atrl", 40))
BASELINES = ("random", "greedy", "local_search@8000")
EPISODES = 100


def _train(name: str, iterations: int, out: Path, seed: int, quiet: bool) -> Path:
    import aehrl_core as ae
    from aehrl_core.train import checkpoint as ck

    run_dir = out / "runs" / name
    if (run_dir / ck.STATE).is_file():
        import json

        import torch

        state = ck.load_tensors(run_dir / ck.STATE)
        done = int(state["trainer"]["iteration"])
        if done >= iterations and json.loads(state["run"]).get("best"):
            print(f"  {name}: already trained ({done} iterations) in {run_dir}")
            return run_dir
        del torch
        print(f"  {name}: resuming at iteration {done}")
        ae.train_model(resume=run_dir, iterations=iterations, progress=not quiet)
    else:
        import shutil

        shutil.rmtree(run_dir, ignore_errors=True)  # a run killed before its first checkpoint has nothing to keep
        ae.train_model(name, "setting_a", iterations=iterations, seed=seed, out=run_dir, progress=not quiet)
    return run_dir


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aehrl_core.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo", help="output folder (default: demo/)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=EPISODES)
    parser.add_argument("--scale", type=float, default=1.0, help="multiply every training budget (e.g. 0.1 to try it)")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    from aehrl_core.errors import AehrlError

    try:
        return _run(args)
    except AehrlError as exc:
        print(f"demo: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ndemo: interrupted; run it again to resume where it stopped", file=sys.stderr)
        return 130


def _run(args: argparse.Namespace) -> int:
    from aehrl_core.evaluate.compare import compare
    from aehrl_core.evaluate.runner import evaluate, machine

    out = Path(args.out)
    start = time.time()
    info = machine()
    print(f"aehrl demo on {info['cpus']} CPU(s), {info['processor']}, load average {info['load_average']}")
    print(f"1/3 training on setting_a (MLflow store: {os.environ.get('MLFLOW_TRACKING_URI', 'sqlite:///mlflow.db')})")
    checkpoints = []
    for name, iterations in MODELS:
        t0 = time.time()
        checkpoints.append(str(_train(name, max(1, round(iterations * args.scale)), out, args.seed, args.quiet)))
        print(f"  {name}: {time.time() - t0:.0f} s")
    print(f"2/3 evaluating on {args.episodes} unseen contexts of setting_a")
    report = evaluate([*checkpoints, *BASELINES], "setting_a", episodes=args.episodes, seed=args.seed,
                      out=out / "evaluation-setting_a.json", progress=not args.quiet)
    print("3/3 comparison")
    done = compare([report["path"]], out / "comparison")["setting_a"]
    print()
    print(done["markdown"])
    pictures = _pictures(out, checkpoints[0], args.seed)
    print(f"files: {', '.join(done['files'])}")
    print(f"pictures: {', '.join(str(p) for p in pictures)}")
    print(f"training curves: {out}/runs/*/curve.png; MLflow UI: `aehrl ui` (runs tagged aehrl.setting=setting_a)")
    print(f"demo finished in {(time.time() - start) / 60:.1f} min")
    return 0


def _pictures(out: Path, checkpoint: str, seed: int) -> list[Path]:
    import aehrl_core as ae
    from aehrl_core.evaluate import plots

    folder = out / "pictures"
    folder.mkdir(parents=True, exist_ok=True)
    policy = ae.load_policy(checkpoint)
    context = policy.scenario.context("evaluation", seed, 0)
    result = policy.scenario.simulate(context, policy.assign(context))
    made = [plots.timeline(context, result, folder / "aehrl4-timeline.png", title="AeHRL4, evaluation context 0").path,
            plots.mission_map(context, result, folder / "aehrl4-map.png", title="AeHRL4, evaluation context 0").path]
    attention = policy.attention(context)
    made.append(plots.attention_map(context, attention, list(attention)[-1], folder / "aehrl4-attention.png").path)
    return made


if __name__ == "__main__":
    sys.exit(main())
