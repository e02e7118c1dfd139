"""Mean expected score, makespan and time per plan of the non-learning baselines (and of trained runs).

    python benchmarks/baselines.py --setting a --contexts 20
    python benchmarks/baselines.py --setting c --contexts 3 --budgets 1000
    python benchmarks/baselines.py --setting setting_a_30min --contexts 100 --budgets 2000 --runs RUN
    python benchmarks/baselines.py --setting setting_a_30min --contexts 100 --budgets --runs RUN  # no search

Contexts are the first N of the evaluation stream (seed 0), the same ones every evaluation uses;
local search runs with seed = context index; ``--runs`` adds trained models, greedy-decoded one context at
a time. Timings depend on what else the machine runs, so the load average is printed beside them.

With a deadline (a scenario's ``deadline_s``) three columns more: the share of plans whose every
classification ends by the deadline (a robot leaves a POI before its classification ends, so such a plan's
makespan is at most the deadline plus the drive back), the mean overrun past it in seconds (0 for those
plans), and the share of POIs classified after it (they score 0).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import aehrl_core as ae


def overrun(result, deadline: float) -> tuple[float, float]:
    """Seconds the plan's last classification ends past ``deadline`` (0 if none does), and its share of POIs
    classified after it."""
    ends = [t.end for t in result.tasks.values()]
    return max(0.0, max(ends) - deadline), float(np.mean([e > deadline for e in ends]))


def run(planner, scenario, contexts, *, deadline: float | None = None, **kwargs
        ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Scores, makespans, mean seconds per plan and (with a ``deadline``) overruns and late shares of
    ``planner`` over ``contexts``."""
    scores, makespans, seconds, late = [], [], 0.0, []
    for n, context in enumerate(contexts):
        start = time.perf_counter()
        plan = planner(scenario, context, seed=n, **kwargs)
        seconds += time.perf_counter() - start
        result = scenario.simulate(context, plan)
        scores.append(result.expected)
        makespans.append(result.makespan)
        if deadline is not None:
            late.append(overrun(result, deadline))
    return np.array(scores), np.array(makespans), seconds / len(contexts), np.array(late)


def learned(run_dir: str, scenario):
    """A trained run as a planner of ``scenario``: its greedy plan of one context."""
    policy = ae.load_policy(run_dir, scenario=scenario)
    return lambda scenario, context, seed: policy.assign(context, seed=seed)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="a", help="a, b, c or a scenario file (default: a)")
    parser.add_argument("--contexts", type=int, default=20, help="evaluation contexts (default: 20)")
    parser.add_argument("--budgets", type=int, nargs="*", default=[1000, 8000],
                        help="local-search budgets in simulations (default: 1000 8000; none: no local search)")
    parser.add_argument("--runs", nargs="*", default=[], help="trained model folders, greedy-decoded")
    args = parser.parse_args(argv)
    scenario = ae.load_scenario(f"setting_{args.setting}" if args.setting in ("a", "b", "c") else args.setting)
    plugins = scenario.plugins.baselines
    contexts = [scenario.context("evaluation", 0, n) for n in range(args.contexts)]
    total = np.mean([scenario.compile(c).total_points for c in contexts])
    print(f"{scenario.name}: {args.contexts} evaluation contexts (seed 0), mean sum of points {total:.0f}; "
          f"load average {os.getloadavg()[0]:.2f}")
    deadline = getattr(scenario.config, "deadline_s", None)  # a scenario plugin without deadlines has none
    print(f"{'method':<22} {'expected':>16} {'makespan s':>11} {'s / plan':>9}"
          + ("" if deadline is None else f" {'in time':>8} {'overrun s':>10} {'POIs late':>10}"))
    rows = [("random", plugins.get("random"), {}), ("greedy", plugins.get("greedy"), {})]
    rows += [(f"local_search@{b}", plugins.get("local_search"), {"budget": b}) for b in args.budgets]
    rows += [(path, learned(path, scenario), {}) for path in args.runs]
    for name, planner, kwargs in rows:
        scores, makespans, seconds, late = run(planner, scenario, contexts, deadline=deadline, **kwargs)
        sd = scores.std(ddof=1) if len(scores) > 1 else 0.0
        cells = "" if deadline is None else \
            f" {np.mean(late[:, 0] == 0):8.2f} {late[:, 0].mean():10.0f} {late[:, 1].mean():10.3f}"
        print(f"{name:<22} {scores.mean():8.1f} +- {sd:5.1f} {makespans.mean():11.0f} {seconds:9.3f}{cells}",
              flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
