"""Training throughput: contexts per second through full training iterations, and where the time goes.

    .venv/bin/python benchmarks/train.py [--settings a b c] [--iterations 3] [--model aehrl4] [--busy]

A setting is a letter (``a``: setting_a) or a scenario's name (``mix``: setting_mix, whose iterations each
draw a team size: their sizes are printed beside their times).

Uses the hierarchy's default trainer settings (see docs/training.md; ``--set threads=1`` or
``--set lookahead=false`` to try others). Each phase is shown in seconds and as a share of the iteration; with
``lookahead`` the simulation runs in the workers while this process updates, so ``simulate`` is only the time this
process waits for it. ``cpu`` is the CPU used per second of wall time (100 % = one core busy), of this process
(``main``) and of the simulator workers together. The first iteration (worker start-up) is not timed. A hierarchy with the imitation warm start
(aehrl4: its first 20 iterations learn local search's plans) times warm-start iterations first: each kind
of iteration gets a row of its own, with the phases its metrics name (``time/*``; ``-`` where that kind
has no such phase), and ``--set imitation.iterations=0`` times PPO iterations alone. ``--busy`` measures
each setting twice, quiet and then with one core-bound process beside it (a Python loop, as another
user's job or a second training would be), and prints the slowdown: the thread and worker defaults are
chosen to keep it small.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time

#: the phases of an iteration, as its metrics name them (``time/<phase>_s``), in the table's order
PHASES = ("teacher", "rollout", "simulate", "forward", "backward", "update")


def _spin(stop) -> None:
    """One core-bound process: what a second user's job does to the machine."""
    n = 0
    while not stop.is_set():
        for _ in range(100_000):
            n += 1


def kind(row: dict[str, float]) -> str:
    """``imitation`` for a warm-start iteration's metrics (it logs ``imitation/*``), else ``ppo``."""
    return "imitation" if any(key.startswith("imitation/") for key in row) else "ppo"


def by_kind(timed: list[tuple[float, dict[str, float]]]) -> dict[str, tuple[int, float, dict[str, float]]]:
    """Per kind of iteration, in the order first timed: how many, their mean seconds, and the mean of every
    metric all of them logged."""
    out = {}
    for name in dict.fromkeys(kind(row) for _, row in timed):
        rows = [(wall, row) for wall, row in timed if kind(row) == name]
        keys = set.intersection(*(set(row) for _, row in rows))
        out[name] = (len(rows), sum(w for w, _ in rows) / len(rows),
                     {k: sum(row[k] for _, row in rows) / len(rows) for k in keys})
    return out


def _phase(mean: dict[str, float], phase: str, wall: float) -> str:
    """A phase's seconds per iteration and its share of the iteration (``-`` where this kind has no such phase)."""
    value = mean.get(f"time/{phase}_s")
    return f"{'-' if value is None else f'{value:.2f} {value / wall:>3.0%}':>12}"


def cpu_seconds(process) -> tuple[float, float]:
    """CPU seconds (user + system) so far of this process and of its children alive now (the simulator workers)."""
    import psutil

    def used(p) -> float:
        try:
            t = p.cpu_times()
            return t.user + t.system
        except psutil.NoSuchProcess:
            return 0.0

    return used(process), sum(used(c) for c in process.children(recursive=True))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="+", default=["a", "b", "c"])
    parser.add_argument("--iterations", type=int, default=3, help="timed iterations after the warm-up one")
    parser.add_argument("--model", default="aehrl4", help="hierarchy file or name")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a trainer setting, as aehrl train --set (e.g. batch_contexts=2 for a tiny run)")
    parser.add_argument("--busy", action="store_true", help="also measure beside one core-bound process")
    args = parser.parse_args(argv)

    import torch

    import aehrl_core as ae
    from aehrl_core.config.hierarchy import hierarchy_path, load_hierarchy
    from aehrl_core.models.batch import team_size
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.plugins import default_plugins
    from aehrl_core.train.rollout import Scorer
    from aehrl_core.train.run import parse_overrides, resolve_trainer

    import psutil

    me = psutil.Process()
    plugins = default_plugins()
    hierarchy = load_hierarchy(hierarchy_path(args.model), plugins=plugins)
    print(f"load average before: {os.getloadavg()[0]:.2f} (other CPU work running slows torch badly)")
    print(f"{'setting':<10}{'kind':<11}{'plans/it':>9}{'ctx/s':>8}" + "".join(f"{p:>12}" for p in PHASES)
          + f"{'cpu':>6}{'main':>6}{'workers':>8}  (seconds per iteration and share of it; CPU % of one core)")
    for name in args.settings:
        scenario = ae.load_scenario(name)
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
                    timed, cpu = [], []
                    for _ in range(args.iterations):
                        t0, c0 = time.perf_counter(), cpu_seconds(me)
                        row = trainer.iteration()
                        timed.append((time.perf_counter() - t0, row))
                        cpu.append(tuple(b - a for a, b in zip(c0, cpu_seconds(me))))
                finally:
                    if spinner is not None:
                        stop.set()
                        spinner.join()
                walls[label] = sum(w for w, _ in timed) / len(timed)
                sizes = [team_size(trainer.contexts(it)[1][0]) for it in range(trainer.iterations_done - len(timed),
                                                                                  trainer.iterations_done)]
                if len(set(sizes)) > 1:  # a setting with team-size ranges: each iteration's size beside its time
                    print(f"{'':<10}by iteration (humans/robots/POIs: seconds): " + ", ".join(
                        f"{'/'.join(map(str, size))}: {wall:.2f}" for size, (wall, _) in zip(sizes, timed)))
                for what, (count, wall, mean) in by_kind(timed).items():
                    plans = config.batch_contexts * (config.samples_per_context if what == "ppo" else 1)
                    rows = [n for n, (_, row) in enumerate(timed) if kind(row) == what]
                    main_s, workers_s = (sum(cpu[n][part] for n in rows) / (wall * len(rows)) for part in (0, 1))
                    print(f"{scenario.name + ('' if label == 'quiet' else ' +busy'):<10}{what:<11}{plans:>9}"
                          f"{config.batch_contexts / wall:>8.1f}" + "".join(_phase(mean, p, wall) for p in PHASES)
                          + f"{main_s + workers_s:>6.0%}{main_s:>6.0%}{workers_s:>8.0%}"
                          + f"   {wall:.2f} s/iteration ({count} timed)")
            if args.busy:
                print(f"{'':<10}beside one core-bound process: {walls['busy'] / walls['quiet']:.2f}x the quiet time "
                      f"(threads={config.threads}, workers={config.workers})")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
