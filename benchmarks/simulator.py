"""Simulator speed and the physics fidelity's figure of docs/model.md §5.

Prints three small tables, all on one core in this one process (no workers):

(a) kinematic plans per second on settings a, b and c: random plans (the RA baseline's index
    arrays, drawn beforehand) through ``scenario.expected``; each context is compiled once,
    outside the clock;
(b) what the physics fidelity costs per setting-a context: one random plan, seconds of CPU
    and of wall clock for ``scenario.expected(..., fidelity="physics")``;
(c) the criterion of docs/model.md §5 on the same contexts and plans: mean |physics - kinematic|
    expected score, mean sum of points, and their ratio (must stay within 2 %).

The load average before and after says what else was running. Nothing here asserts on time.

    .venv/bin/python benchmarks/simulator.py [--contexts 50] [--plans 100]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import aehrl_core as ae
from aehrl_core.baselines.random import random_choice

SETTINGS = ("setting_a", "setting_b", "setting_c")
FIDELITY_BOUND = 0.02


def kinematic_rate(name: str, contexts: int, plans: int) -> tuple[float, int]:
    """Plans per second (CPU) of the kinematic fidelity on ``contexts`` contexts x ``plans`` random plans."""
    scenario = ae.load_scenario(name)
    cpu, count = 0.0, 0
    for index in range(contexts):
        context = scenario.context("evaluation", 0, index)
        compiled = scenario.compile(context)
        rng = np.random.default_rng(index)
        choices = [random_choice(scenario, context, rng) for _ in range(plans)]
        start = time.process_time()
        for choice in choices:
            scenario.expected(compiled, choice, fidelity="kinematic")
        cpu += time.process_time() - start
        count += plans
    return count / cpu, count


def physics_figure(contexts: int) -> dict[str, float]:
    """Per setting-a context, one random plan: physics cost and |physics - kinematic| expected score."""
    scenario = ae.load_scenario("setting_a")
    cpu, wall, gaps, points = [], [], [], []
    for index in range(contexts):
        context = scenario.context("evaluation", 0, index)
        compiled = scenario.compile(context)
        choice = random_choice(scenario, context, np.random.default_rng(index))
        kinematic, _ = scenario.expected(compiled, choice, fidelity="kinematic")
        start_cpu, start_wall = time.process_time(), time.perf_counter()
        physics, _ = scenario.expected(compiled, choice, fidelity="physics")
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start_wall)
        gaps.append(abs(physics - kinematic))
        points.append(compiled.total_points)
    return {"cpu_mean": float(np.mean(cpu)), "cpu_max": float(np.max(cpu)), "wall_mean": float(np.mean(wall)),
            "gap": float(np.mean(gaps)), "gap_max": float(np.max(gaps)), "points": float(np.mean(points))}


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--contexts", type=int, default=50,
                        help="setting-a contexts for (b) and (c); (a) uses at most 10 per setting (default 50)")
    parser.add_argument("--plans", type=int, default=100, help="random plans per context for (a) (default 100)")
    args = parser.parse_args(argv)

    print(f"cpus {os.cpu_count()}, load average (1, 5, 15 min) before: {load()}")
    print("\n(a) kinematic fidelity, random plans, one core")
    print(f"{'setting':<10} {'plans':>7} {'plans/s':>10}")
    for name in SETTINGS:
        rate, count = kinematic_rate(name, min(args.contexts, 10), args.plans)
        print(f"{name:<10} {count:>7} {rate:>10.0f}")

    figure = physics_figure(args.contexts)
    print(f"\n(b) physics fidelity, setting_a, one random plan per context ({args.contexts} contexts)")
    print(f"{'cpu s mean':>11} {'cpu s max':>10} {'wall s mean':>12}")
    print(f"{figure['cpu_mean']:>11.3f} {figure['cpu_max']:>10.3f} {figure['wall_mean']:>12.3f}")

    ratio = figure["gap"] / figure["points"]
    print(f"\n(c) docs/model.md, 5: mean |physics - kinematic| expected score over {args.contexts} contexts")
    print(f"{'mean |gap|':>11} {'max |gap|':>10} {'mean points':>12} {'ratio':>8} {'bound':>6}")
    print(f"{figure['gap']:>11.2f} {figure['gap_max']:>10.2f} {figure['points']:>12.1f} {ratio:>8.2%} "
          f"{FIDELITY_BOUND:>6.0%}  {'ok' if ratio <= FIDELITY_BOUND else 'OVER'}")
    print(f"\nload average after: {load()}")


if __name__ == "__main__":
    main()
