"""Planning latency: milliseconds per plan of ``load_policy(run).assign_many``, beside the greedy heuristic's.

For settings a, b and c, ``N`` evaluation contexts at once (1, 8 and 64 by default; ``N = 1`` is
``assign(context)``, one team at a time) through the run's policy with greedy decoding, and the
surveillance plugin's ``greedy`` baseline (``plugins.baselines``) planning the same contexts one by
one, in the same process and the same minute. ``ratio`` is the policy's time per plan over the
greedy heuristic's (docs/training.md, "Planning one team at a time").

Each cell times whole calls (context features, plan-states, decoding and the plans' conversion) over
``--contexts`` contexts (16; several calls for ``N`` below it, one call for ``N`` above it), the median
of ``--repeats`` rounds after a warm-up call; the heuristic gets the same rounds. Without ``--run`` a small AeHRL4 run is trained
first in a temporary folder (one PPO iteration of setting a: the weights do not change the cost, and
the model plans any team size). torch runs on ``--threads`` intra-op threads (1 by default: one
team's tensors are tiny, and the machine may be shared). The load average before and after says
what else was running. Nothing here asserts on time.

    .venv/bin/python benchmarks/assign.py [--run OUT] [--settings a b c] [--sizes 1 8 64] [--contexts 16]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import torch

import aehrl_core as ae


def small_run(out: Path) -> Path:
    """A one-iteration AeHRL4 run of setting a in ``out`` (about a minute on two cores)."""
    ae.train_model("aehrl4", "setting_a", iterations=1, out=out, tracking=False, progress=False,
                   overrides={"imitation": {"iterations": 0}, "batch_contexts": 8, "samples_per_context": 2,
                              "validation_contexts": 4, "workers": 0})
    return out


def per_plan(fn: Callable[[], object], plans: int, repeats: int) -> float:
    """Median milliseconds per plan of ``fn`` (which makes ``plans`` plans), after one warm-up call."""
    fn()
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls) / plans * 1e3


def bench_setting(run: Path, name: str, sizes: Sequence[int], count: int, repeats: int) -> list[tuple]:
    """``[(N, policy ms/plan, greedy ms/plan)]`` for one setting."""
    scenario = ae.load_scenario(f"setting_{name}")
    policy = ae.load_policy(run, scenario=scenario)
    contexts = list(scenario.contexts("evaluation", 0, max(count, *sizes)))
    greedy = scenario.plugins.baselines.get("greedy")
    rows = []
    for n in sizes:
        used = contexts[:max(n, count // n * n)]
        groups = [used[i:i + n] for i in range(0, len(used), n)]
        if n == 1:
            mine = per_plan(lambda: [policy.assign(g[0]) for g in groups], len(used), repeats)
        else:
            mine = per_plan(lambda: [policy.assign_many(g) for g in groups], len(used), repeats)
        theirs = per_plan(lambda: [greedy(scenario, c) for c in used], len(used), repeats)
        rows.append((len(groups[0]), mine, theirs))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, help="a training run's folder (default: train a small one)")
    parser.add_argument("--settings", nargs="+", default=["a", "b", "c"], choices=["a", "b", "c"])
    parser.add_argument("--sizes", nargs="+", type=int, default=[1, 8, 64], help="contexts per call")
    parser.add_argument("--contexts", type=int, default=16,
                        help="contexts timed per round (at least one call's worth)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    args = parser.parse_args(argv)

    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as tmp:
        run = args.run or small_run(Path(tmp) / "aehrl4")
        before = os.getloadavg()
        print(f"assign latency: {run if args.run else 'a one-iteration AeHRL4 run'}, greedy decoding, "
              f"{args.contexts} contexts a round, median of {args.repeats}; torch {torch.__version__} on "
              f"{args.threads} thread(s), {platform.machine()}, {os.cpu_count()} CPUs")
        print(f"load average before: {before[0]:.2f} {before[1]:.2f} {before[2]:.2f} (1, 5, 15 min)")
        print(f"{'setting':<8}{'k/i/j':<10}{'contexts':>9}{'policy ms/plan':>16}{'plans/s':>9}"
              f"{'greedy ms/plan':>16}{'ratio':>7}")
        for name in args.settings:
            config = ae.load_scenario(f"setting_{name}").config
            sizes = f"{config.humans}/{config.robots}/{config.tasks}"
            for n, mine, theirs in bench_setting(run, name, args.sizes, args.contexts, args.repeats):
                print(f"{name:<8}{sizes:<10}{n:>9}{mine:>16.1f}{1e3 / mine:>9.1f}{theirs:>16.1f}"
                      f"{mine / theirs:>7.2f}", flush=True)
    after = os.getloadavg()
    print(f"load average after:  {after[0]:.2f} {after[1]:.2f} {after[2]:.2f} (1, 5, 15 min)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
