"""What one forward pass of the policy costs: plans per second of AeHRL4 on the CPU.

For settings a, b and c, one batch of ``--batch`` evaluation contexts (256 by default) through an
untrained AeHRL4 (the weights do not change the cost), with ``torch.set_num_threads(--threads)``
(2 by default, as training uses):

- ``greedy``: greedy decoding, ``torch.no_grad()`` (evaluation);
- ``sample``: sampling with a seeded generator, ``torch.no_grad()`` (PPO rollouts);
- ``score``: the teacher-forced pass that scores the sampled plans, ``torch.no_grad()``;
- ``score+bwd``: the same pass with gradients plus ``backward()`` (one PPO minibatch step, no
  optimiser).

Each figure is the median of up to ``--repeats`` timed passes (fewer once a cell has taken
``--budget`` seconds), after one untimed warm-up pass on 8 of the contexts; context generation and
feature extraction stay outside the clock. ``cpu/wall`` is process CPU time over wall time: near
the thread count the CPUs were ours; far below it, something else was running (two torch threads
beside other CPU-heavy processes on two cores can be 10-100x slower than one thread,
docs/training.md). ``--threads 2 1`` prints a table per thread count. The load average before and
after says what else was running. Nothing here asserts on time.

    .venv/bin/python benchmarks/policy.py [--batch 256] [--repeats 3] [--threads 2 [1]] [--settings a b c]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable

import torch

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.hierarchy import build_policy
from aehrl_core.plugins import default_plugins

PASSES = ("greedy", "sample", "score", "score+bwd")


def timed(fn: Callable[[], object], warm_up: Callable[[], object], repeats: int, budget: float
          ) -> tuple[float, float, int]:
    """``(median wall seconds, CPU seconds / wall seconds, passes)`` of ``fn``."""
    warm_up()
    walls, cpus = [], []
    while len(walls) < repeats and (not walls or sum(walls) < budget):
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), sum(cpus) / sum(walls), len(walls)


def passes(policy, batch: ContextBatch) -> dict[str, Callable[[], object]]:
    """The four timed passes over ``batch``."""
    with torch.no_grad():
        actions = policy(batch, generator=torch.Generator().manual_seed(0)).actions

    def greedy():
        with torch.no_grad():
            return policy(batch, greedy=True)

    def sample():
        with torch.no_grad():
            return policy(batch, generator=torch.Generator().manual_seed(1))

    def score():
        with torch.no_grad():
            return policy(batch, actions)

    def score_backward():
        policy.zero_grad(set_to_none=True)
        out = policy(batch, actions)
        loss = sum(lp.sum() for lp in out.logp) + out.values.sum()
        loss.backward()

    return {"greedy": greedy, "sample": sample, "score": score, "score+bwd": score_backward}


def bench_setting(name: str, hierarchy: str, batch_size: int, repeats: int, budget: float
                  ) -> dict[str, tuple[float, float, int]]:
    scenario = ae.load_scenario(f"setting_{name}")
    plugins = default_plugins()
    policy = build_policy(load_hierarchy(hierarchy, plugins=plugins), scenario, plugins, seed=0)
    batch = ContextBatch.from_contexts(scenario, list(scenario.contexts("evaluation", 0, batch_size)))
    full, small = passes(policy, batch), passes(policy, batch.index(slice(0, 8)))
    return {p: timed(full[p], small[p], repeats, budget) for p in PASSES}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, nargs="+", default=[2], help="torch threads; several: a table each")
    parser.add_argument("--budget", type=float, default=30.0, help="stop repeating a cell after this many seconds")
    parser.add_argument("--settings", nargs="+", default=["a", "b", "c"], choices=["a", "b", "c"])
    parser.add_argument("--hierarchy", default="aehrl4", help="hierarchy file or name (default: aehrl4)")
    args = parser.parse_args(argv)

    before = os.getloadavg()
    print(f"policy forward cost: {args.hierarchy}, batch {args.batch}, median of up to {args.repeats} passes; "
          f"torch {torch.__version__}, {platform.machine()}, {os.cpu_count()} CPUs")
    print(f"load average before: {before[0]:.2f} {before[1]:.2f} {before[2]:.2f} (1, 5, 15 min)")
    for threads in args.threads:
        torch.set_num_threads(threads)
        print()
        print(f"torch.set_num_threads({threads})")
        print(f"{'setting':<8} {'k/i/j':<10}" + "".join(f"{p + ' plans/s':>19} {'cpu/wall':>9}" for p in PASSES)
              + "  passes")
        for name in args.settings:
            rows = bench_setting(name, args.hierarchy, args.batch, args.repeats, args.budget)
            config = ae.load_scenario(f"setting_{name}").config
            sizes = f"{config.humans}/{config.robots}/{config.tasks}"
            cells = "".join(f"{args.batch / wall:>19.1f} {util:>9.2f}" for wall, util, _ in rows.values())
            counts = "/".join(str(n) for _, _, n in rows.values())
            print(f"{name:<8} {sizes:<10}{cells}  {counts}", flush=True)
    after = os.getloadavg()
    print()
    print(f"load average after:  {after[0]:.2f} {after[1]:.2f} {after[2]:.2f} (1, 5, 15 min)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
