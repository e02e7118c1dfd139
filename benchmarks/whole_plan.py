"""A whole-plan model (docs/model.md §6.7) beside its reference and local search, on the same contexts, timed in one run.

    python benchmarks/whole_plan.py RUN --setting setting_a --contexts 500 --search 8 \\
        --contenders "" +passes4+samples16 +passes8+samples16

Contexts are the first N of the evaluation stream (seed 0), the ones ``aehrl evaluate`` uses. Each learned
contender (``RUN`` plus the suffix, as ``aehrl evaluate`` names it: ``""`` is one greedy pass) plans the
contexts in batches of ``--chunk`` through ``load_policy(RUN).assign_with_trace``, its milliseconds per plan the
batch's time over its size, with a row of its plans before the fallback to the reference's (from the trace); greedy and local search plan one context at a time in this process, local search
(``--budget`` simulations, seed = context index) on the first ``--search`` contexts only. Printed per row: the
mean expected score, its ratio to greedy on the same contexts, the makespan, ms per plan, the ratio of local
search's time per plan to it, and on the searched contexts the ratio to local search's score. The load
average is printed: timings are only comparable when nothing else runs.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import aehrl_core as ae
from aehrl_core.planning.assign import PassTrace
from aehrl_core.planning.decoding import Decoding


def plan_all(planner, scenario, contexts) -> tuple[np.ndarray, np.ndarray, float]:
    scores, makespans, seconds = [], [], 0.0
    for n, context in enumerate(contexts):
        start = time.perf_counter()
        plan = planner(scenario, context, seed=n)
        seconds += time.perf_counter() - start
        result = scenario.simulate(context, plan)
        scores.append(result.expected)
        makespans.append(result.makespan)
    return np.array(scores), np.array(makespans), seconds / len(contexts)


def plan_learned(policy, scenario, contexts, decoding: Decoding, chunk: int
                 ) -> tuple[np.ndarray, np.ndarray, float, tuple[np.ndarray, np.ndarray] | None]:
    """Scores, makespans and seconds per plan; and for a reference model the scores and makespans of its passes
    before the fallback (None for any other)."""
    policy.assign_many(contexts[:1], decoding)  # warm-up: torch's first calls pick kernels
    scores, makespans, seconds, decoded = [], [], 0.0, []
    for start in range(0, len(contexts), chunk):
        part = contexts[start:start + chunk]
        t0 = time.perf_counter()
        plans, trace = policy.assign_with_trace(part, decoding)
        seconds += time.perf_counter() - t0
        decoded += [t.decoded for t in trace or [] if isinstance(t, PassTrace)]
        for context, plan in zip(part, plans):
            result = scenario.simulate(context, plan)
            scores.append(result.expected)
            makespans.append(result.makespan)
    before = (np.array([d.score for d in decoded]), np.array([d.makespan for d in decoded])) if decoded else None
    return np.array(scores), np.array(makespans), seconds / len(contexts), before


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a whole-plan model's run directory (aehrl train --out)")
    parser.add_argument("--setting", default="setting_a")
    parser.add_argument("--contexts", type=int, default=100)
    parser.add_argument("--contenders", nargs="*", default=["", "+passes4+samples16"],
                        help="suffixes of RUN: '' (one greedy pass), +passesK, +samplesN, +augK")
    parser.add_argument("--search", type=int, default=4, help="contexts local search plans (the first ones)")
    parser.add_argument("--budget", type=int, default=8000, help="local search's simulations per plan")
    parser.add_argument("--chunk", type=int, default=50, help="contexts per assign_many call")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(2)
    scenario = ae.load_scenario(args.setting)
    contexts = list(scenario.contexts("evaluation", 0, args.contexts))
    baselines = scenario.plugins.baselines
    print(f"{args.setting}: {len(contexts)} evaluation contexts; load average {os.getloadavg()[0]:.2f}")
    greedy, greedy_ms, greedy_s = plan_all(baselines.get("greedy"), scenario, contexts)
    m = args.search
    search, search_ms, search_s = plan_all(lambda s, c, seed: baselines.get("local_search")(s, c, seed=seed,
                                                                                           budget=args.budget),
                                           scenario, contexts[:m]) if m else (np.array([]), np.array([]), float("nan"))
    rows = [("greedy", greedy, greedy_ms, greedy_s)]
    policy = ae.load_policy(args.run, scenario=scenario)
    for suffix in args.contenders:
        scores, makespans, seconds, before = plan_learned(policy, scenario, contexts, Decoding.parse(suffix),
                                                          args.chunk)
        rows.append((f"{policy.name}{suffix or ' (1 pass)'}", scores, makespans, seconds))
        if before is not None:
            rows.append((f"{policy.name}{suffix}, before fallback", *before, seconds))
    head = f"{'contender':<34} {'APS':>7} {'x greedy':>8} {'makespan':>8} {'ms/plan':>9} {'LS time /':>9}"
    print(head + (f" {'x LS@' + str(args.budget) + f' ({m})':>14}" if m else ""))
    for name, scores, makespans, seconds in rows:
        line = (f"{name:<34} {scores.mean():7.1f} {scores.mean() / greedy.mean():8.3f} {makespans.mean():8.0f} "
                f"{seconds * 1e3:9.1f} {search_s / seconds:9.1f}")
        if m:
            line += f" {scores[:m].mean() / search.mean():14.3f}"
        print(line)
    if m:
        print(f"{'local_search@' + str(args.budget) + f' (first {m})':<34} {search.mean():7.1f} "
              f"{search.mean() / greedy[:m].mean():8.3f} {search_ms.mean():8.0f} {search_s * 1e3:9.1f} {1.0:9.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
