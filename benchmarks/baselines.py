"""Mean expected score, makespan and time per plan of the non-learning baselines.

    python benchmarks/baselines.py --setting a --contexts 20
    python benchmarks/baselines.py --setting c --contexts 3 --budgets 1000

Contexts are the first N of the evaluation stream (seed 0), the same ones every evaluation uses;
local search runs with seed = context index. Timings depend on what else the machine runs, so
the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import aehrl_core as ae


def run(planner, scenario, contexts, **kwargs) -> tuple[np.ndarray, np.ndarray, float]:
    """Scores, makespans and mean seconds per plan of ``planner`` over ``contexts``."""
    scores, makespans, seconds = [], [], 0.0
    for n, context in enumerate(contexts):
        start = time.perf_counter()
        plan = planner(scenario, context, seed=n, **kwargs)
        seconds += time.perf_counter() - start
        result = scenario.simulate(context, plan)
        scores.append(result.expected)
        makespans.append(result.makespan)
    return np.array(scores), np.array(makespans), seconds / len(contexts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="a", help="a, b, c or a scenario file (default: a)")
    parser.add_argument("--contexts", type=int, default=20, help="evaluation contexts (default: 20)")
    parser.add_argument("--budgets", type=int, nargs="+", default=[1000, 8000],
                        help="local-search budgets in simulations (default: 1000 8000)")
    args = parser.parse_args(argv)
    scenario = ae.load_scenario(f"setting_{args.setting}" if args.setting in ("a", "b", "c") else args.setting)
    plugins = scenario.plugins.baselines
    contexts = [scenario.context("evaluation", 0, n) for n in range(args.contexts)]
    total = np.mean([scenario.compile(c).total_points for c in contexts])
    print(f"{scenario.name}: {args.contexts} evaluation contexts (seed 0), mean sum of points {total:.0f}; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'method':<22} {'expected':>16} {'makespan s':>11} {'s / plan':>9}")
    rows = [("random", plugins.get("random"), {}), ("greedy", plugins.get("greedy"), {})]
    rows += [(f"local_search@{b}", plugins.get("local_search"), {"budget": b}) for b in args.budgets]
    for name, planner, kwargs in rows:
        scores, makespans, seconds = run(planner, scenario, contexts, **kwargs)
        sd = scores.std(ddof=1) if len(scores) > 1 else 0.0
        print(f"{name:<22} {scores.mean():8.1f} +- {sd:5.1f} {makespans.mean():11.0f} {seconds:9.3f}", flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
