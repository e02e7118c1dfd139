"""Training throughput: contexts per second through full PPO iterations, and where the time goes.

    .venv/bin/python benchmarks/train.py [--settings a b c] [--iterations 3] [--model aehrl4] [--busy]

Uses the hierarchy's default trainer settings (see docs/training.md; ``--set threads=1`` to try
others). The first iteration (worker start-up) is not timed. ``--busy`` measures each setting twice,
quiet and then with one core-bound process beside it (a Python loop, as another user's job or a
second training would be), and prints the slowdown: the thread and worker defaults are chosen to
keep it small.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time


def _spin(stop) -> None:
    """One core-bound process: what a second user's job does to the machine."""
    n = 0
    while not stop.is_set():
        for _ in range(100_000):
            n += 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="+", default=["a", "b", "c"])
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--model", default="aehrl4")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--busy", action="store_true", help="also measure beside one core-bound process")
    args = parser.parse_args()

    import torch

    import aehrl_core as ae
    from aehrl_core.config.hierarchy import hierarchy_path, load_hierarchy
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.plugins import default_plugins
    from aehrl_core.train.rollout import Scorer
    from aehrl_core.train.run import parse_overrides, resolve_trainer

    plugins = default_plugins()
    hierarchy = load_hierarchy(hierarchy_path(args.model), plugins=plugins)
    print(f"load average before: {os.getloadavg()[0]:.2f} (other CPU work running slows torch badly)")
    print(f"{'setting':<10}{'plans/it':>9}{'ctx/s':>8}{'plans/s':>9}{'rollout':>9}{'simulate':>9}"
          f"{'forward':>9}{'backward':>9}  (seconds per iteration)")
    for name in args.settings:
        scenario = ae.load_scenario(f"setting_{name}" if len(name) == 1 else name)
        cls, config = resolve_trainer(hierarchy.trainer.type, hierarchy.trainer.params, parse_overrides(args.set),
                                      plugins)
        torch.set_num_threads(config.threads)
        policy = build_policy(hierarchy, scenario, plugins, seed=0)
        with Scorer(scenario, config.workers) as scorer:
            trainer = cls(policy, scenario, config, seed=0, scorer=scorer)
            trainer.iteration()  # warm-up: worker start, first allocations
            walls = {}
            for label in ("quiet", "busy") if args.busy else ("quiet",):
                stop = multiprocessing.Event()
                spinner = multiprocessing.Process(target=_spin, args=(stop,)) if label == "busy" else None
                if spinner is not None:
                    spinner.start()
                    time.sleep(1.0)  # let it take its core
                try:
                    rows = []
                    t0 = time.perf_counter()
                    for _ in range(args.iterations):
                        rows.append(trainer.iteration())
                    wall = walls[label] = (time.perf_counter() - t0) / args.iterations
                finally:
                    if spinner is not None:
                        stop.set()
                        spinner.join()
                mean = {k: sum(r[k] for r in rows) / len(rows) for k in rows[0]}
                plans = config.batch_contexts * config.samples_per_context
                print(f"{scenario.name + ('' if label == 'quiet' else ' +busy'):<10}{plans:>9}"
                      f"{config.batch_contexts / wall:>8.1f}{plans / wall:>9.1f}"
                      f"{mean['time/rollout_s']:>9.2f}{mean['time/simulate_s']:>9.2f}{mean['time/forward_s']:>9.2f}"
                      f"{mean['time/backward_s']:>9.2f}   {wall:.2f} s/iteration")
            if args.busy:
                print(f"{'':<10}beside one core-bound process: {walls['busy'] / walls['quiet']:.2f}x the quiet time "
                      f"(threads={config.threads}, workers={config.workers})")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
