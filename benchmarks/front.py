"""The quality/time front: learned contenders beside greedy and local search, one context a call, in one process.

    python benchmarks/front.py RUN --setting setting_a --contexts 100 --budgets 50 200 1000 \\
        --contenders "" +samples16 +search@50 +search@200 +search@1000 --controls 200

Contexts are the first N of the evaluation stream (seed 0), the ones ``aehrl evaluate`` uses, none of them seen
in training. On each context in turn every contender plans it once, as a user plans one team: greedy, local
search at each ``--budgets`` (simulator calls), and each learned contender (``RUN``
plus a suffix as ``aehrl evaluate`` names it: ``""`` is one pass) through ``load_policy(RUN).assign_with_trace``;
a model with a reference plan also has a row of its passes before the fallback to its reference's plan (the same
call, read from its trace: ``..., before the fallback``);
taking turns context by context, a slow minute slows every contender alike. Each plans context n with the seed
``aehrl evaluate`` gives it (``plan_seed(0, n)``), so greedy's and local search's scores are the evaluation's.
``--controls B`` adds, at budget B, the search's controls (:func:`control`, built from aehrl_core/planning/search.py's
pieces): its walk in a random order from the same start, and in a random order from the reference's plan.

Printed per contender: median milliseconds per plan, mean expected score, its ratio to greedy's on the same
contexts, mean makespan; then at each local search budget's median time, the best learned contender that takes
no longer, and its score over that local search's; then paired differences on the same contexts (mean ± 1.96
standard errors, as a share of the second's score): each search over local search at the same calls and over its
random-order control, and the one pass before the fallback over greedy. The load average before and after says what else ran; nothing
here asserts on time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable

import numpy as np
import torch

import aehrl_core as ae
from aehrl_core.planning.assign import Assignment, PassTrace
from aehrl_core.planning.decoding import Decoding
from aehrl_core.domain.scenario import improver
from aehrl_core.domain.streams import plan_seed
from aehrl_core.models.hierarchy import HierarchicalPolicy
from aehrl_core.models.reference import reference_for
from aehrl_core.planning.search import Choice, Move, PolicyOrder, ranked_moves, search


def contenders(run: str | None, scenario, suffixes: list[str], budgets: list[int], controls: list[int]
               ) -> dict[str, Callable]:
    """``label -> plan(context, seed)`` (a plan in the scenario's index arrays, a Plan or an Assignment of one), in
    the table's order."""
    baselines = scenario.plugins.baselines
    out: dict[str, Callable] = {"greedy": lambda c, n: baselines.get("greedy")(scenario, c, seed=n)}
    for budget in budgets:
        out[f"local_search@{budget}"] = lambda c, n, b=budget: baselines.get("local_search")(scenario, c, seed=n,
                                                                                             budget=b)
    if run is None:
        return out
    policy = ae.load_policy(run, scenario=scenario)
    for suffix in suffixes:
        decoding = Decoding.parse(suffix)
        out[f"{policy.name}{suffix}" if suffix else f"{policy.name}, one pass"] = \
            lambda c, n, d=decoding: policy.assign_with_trace([c], d, seed=n)
    for budget in controls:
        for label, start in (("random order", "best"), ("random order from the reference", "reference")):
            out[f"{policy.name}+search@{budget}, {label}"] = \
                lambda c, n, b=budget, s=start: control(policy.policy, scenario, c, b, seed=n, start=s)
    return out


class RandomOrder:
    """A control's move order: every single change, ranked as the policy's are (layer by layer) but by margins
    drawn from ``rng`` instead of the policy's, a fresh draw for each plan."""

    def __init__(self, rng: np.random.Generator, sizes: dict[str, tuple[int, int]]) -> None:
        self.rng, self.sizes = rng, sizes

    def __call__(self, choice: Choice) -> list[Move]:
        drawn = {name: self.rng.random(shape) for name, shape in self.sizes.items()}
        return ranked_moves(drawn, choice, list(self.sizes))


def control(policy: HierarchicalPolicy, scenario, context, calls: int, *, seed: int, start: str) -> Choice:
    """The search of ``+search@CALLS`` (aehrl_core/planning/search.py) with the policy's order replaced by a random
    one (drawn from ``seed``), from the same start (``start="best"``: the better of the reference's plan and the
    one-pass plan, one simulation) or from the reference's plan (``"reference"``); the scenario's improver finishes
    it as it does the search. What is left of the search is the policy's contribution."""
    compiled = scenario.compile(context)
    policy_order = PolicyOrder(policy, scenario, context, compiled)
    reference = reference_for(scenario, context, policy.config.reference, compiled)
    if start == "best":  # one simulation
        begin = policy_order.start(reference)
        read, choice, score, left = begin.read, begin.choice, begin.score, calls - 1
    else:
        read, choice, score, left = policy_order.proposal(reference), reference.choice, reference.score, calls
    order = RandomOrder(np.random.default_rng([seed, 17]), {name: a.shape for name, a in read.items()})
    finish = improver(scenario, "search@CALLS")
    return search(scenario, context, compiled, choice, score, left, order, finish, seed=seed)[0]


def measure(scenario, planners: dict[str, Callable], count: int) -> dict[str, dict[str, list[float]]]:
    """Per contender its seconds, expected scores and makespans on the first ``count`` evaluation contexts; a
    contender whose trace has passes (:class:`~aehrl_core.planning.assign.PassTrace`) also its plan before the
    fallback, in a row of its own (its seconds the same call's)."""
    rows = {label: {"seconds": [], "expected": [], "makespan": []} for label in planners}
    contexts = list(scenario.contexts("evaluation", 0, count))
    for plan in planners.values():  # warm-up: torch's first calls pick their kernels
        plan(contexts[0], 0)
    for n, context in enumerate(contexts):
        for label, plan in planners.items():
            t0 = time.perf_counter()
            made = plan(context, plan_seed(0, n))
            seconds = time.perf_counter() - t0
            rows[label]["seconds"].append(seconds)
            if isinstance(made, Assignment):
                (made,), trace = made.plans, (made.trace or [None])[0]
                if isinstance(trace, PassTrace):
                    before = rows.setdefault(f"{label}, before the fallback",
                                             {"seconds": [], "expected": [], "makespan": []})
                    for key, value in (("seconds", seconds), ("expected", trace.decoded.score),
                                       ("makespan", trace.decoded.makespan)):
                        before[key].append(value)
            if isinstance(made, dict):
                made = scenario.plan_from_indices(context, made)
            result = scenario.simulate(context, made)
            rows[label]["expected"].append(result.expected)
            rows[label]["makespan"].append(result.makespan)
    return rows


def paired(rows: dict[str, dict[str, list[float]]], budgets: list[int]) -> list[str]:
    """Lines of paired differences on the same contexts, as a share of the second contender's mean score (mean ±
    1.96 standard errors): each search over local search at the same calls and over its random-order control, and
    the one pass before the fallback over greedy."""
    pairs = []
    for label in rows:
        if label.endswith(", before the fallback"):
            pairs.append((label, "greedy"))
        for budget in budgets:
            if label.endswith(f"+search@{budget}"):
                pairs += [(label, f"local_search@{budget}"), (label, f"{label}, random order")]
    out = []
    for a, b in pairs:
        if a in rows and b in rows and len(rows[a]["expected"]) > 1:
            diff = np.array(rows[a]["expected"]) - np.array(rows[b]["expected"])
            base = float(np.mean(rows[b]["expected"]))
            half = 1.96 * diff.std(ddof=1) / np.sqrt(len(diff))
            out.append(f"paired: {a} over {b}: {100 * diff.mean() / base:+.2f} ± {100 * half / base:.2f} % "
                       f"({len(diff)} contexts)")
    return out


def table(rows: dict[str, dict[str, list[float]]], budgets: list[int]) -> str:
    greedy = float(np.mean(rows["greedy"]["expected"]))
    summary = {label: (1e3 * statistics.median(r["seconds"]), float(np.mean(r["expected"])),
                       float(np.mean(r["makespan"]))) for label, r in rows.items()}
    lines = ["| ms / plan | score | x greedy | makespan (s) | contender |", "|---|---|---|---|---|"]
    for label, (ms, score, makespan) in sorted(summary.items(), key=lambda item: item[1][0]):
        lines.append(f"| {ms:.1f} | {score:.1f} | {score / greedy:.3f} | {makespan:.0f} | {label} |")
    learned = {k: v for k, v in summary.items() if k != "greedy" and not k.startswith("local_search")}
    lines += ["", "| at the time of | its ms | its score | best learned that takes no longer | ms | score | ÷ it |",
              "|---|---|---|---|---|---|---|"]
    for budget in budgets:
        ms, score, _ = summary[f"local_search@{budget}"]
        within = {k: v for k, v in learned.items() if v[0] <= ms}
        if within:
            label, (its_ms, its_score, _) = max(within.items(), key=lambda item: item[1][1])
            lines.append(f"| local_search@{budget} | {ms:.1f} | {score:.1f} | {label} | {its_ms:.1f} | {its_score:.1f} "
                         f"| {its_score / score:.3f} |")
        else:
            lines.append(f"| local_search@{budget} | {ms:.1f} | {score:.1f} | none that fast | | | |")
    return "\n".join(lines + [""] + paired(rows, budgets))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", nargs="?", help="a trained run's folder (none: greedy and local search alone)")
    parser.add_argument("--setting", default="setting_a")
    parser.add_argument("--contexts", type=int, default=100)
    parser.add_argument("--budgets", nargs="+", type=int, default=[50, 200, 1000],
                        help="local search's simulator calls (default: 50 200 1000)")
    parser.add_argument("--contenders", nargs="*", default=["", "+samples16", "+search@50", "+search@200",
                                                            "+search@1000"],
                        help="suffixes of RUN, as aehrl evaluate names them ('' is one pass)")
    parser.add_argument("--controls", nargs="*", type=int, default=[], metavar="CALLS",
                        help="budgets at which to add the search's random-order controls")
    parser.add_argument("--threads", type=int, default=1, help="torch's intra-op threads (default 1)")
    parser.add_argument("--json", metavar="FILE", help="also write each contender's per-context seconds, expected "
                                                      "scores and makespans there")
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    scenario = ae.load_scenario(args.setting)
    load = os.getloadavg()[0]
    planners = contenders(args.run, scenario, args.contenders, args.budgets, args.controls)
    t0 = time.perf_counter()
    rows = measure(scenario, planners, args.contexts)
    print(f"{args.setting}: {args.contexts} evaluation contexts, one context a call, {args.threads} torch thread(s); "
          f"load average {load:.2f} before, {os.getloadavg()[0]:.2f} after; {time.perf_counter() - t0:.0f} s")
    print(table(rows, args.budgets))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"setting": args.setting, "contexts": args.contexts, "threads": args.threads, "rows": rows}, fh)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
