"""The baselines' plans of an evaluation: in spawned worker processes where that pays, else in this process; a
contender expected to take longer than :data:`ANNOUNCE_S` says so before it goes on.

The workers import only what a baseline needs (never torch): each rebuilds the scenario once from its config.
"""

from __future__ import annotations

import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from aehrl_core.config.scenario import rebuild_scenario
from aehrl_core.domain.scenario import Scenario
from aehrl_core.durations import duration
from aehrl_core.domain.streams import plan_seed
from aehrl_core.evaluate.contenders import Contender
from aehrl_core.evaluate.rows import score_row
from aehrl_core.plugins import default_plugins

ANNOUNCE_S = 60.0  #: a contender expected to take longer than this says so before it goes on


_W: dict[str, Any] = {}  #: in a worker process: the scenario its initializer rebuilt


def _worker_init(config: dict) -> None:
    _W["scenario"] = rebuild_scenario(config, default_plugins())


def run_baseline(scenario: Scenario, name: str, index: int, seed: int, budget: int | None) -> dict[str, float]:
    """The row of baseline ``name``'s plan for evaluation context ``index``, timed."""
    context = scenario.context("evaluation", seed, index)
    t0 = time.perf_counter()
    plan = scenario.plugins.baselines.get(name)(scenario, context, seed=plan_seed(seed, index), budget=budget)
    seconds = time.perf_counter() - t0
    return score_row(scenario, context, plan, seed, index, seconds)


def _baseline_job(args) -> tuple[int, dict[str, float]]:
    name, index, seed, budget = args
    return index, run_baseline(_W["scenario"], name, index, seed, budget)


class BaselinePool:
    """Spawned workers for the baselines' plans, started at the first contender that uses them."""

    def __init__(self, scenario: Scenario, workers: int) -> None:
        self.scenario, self.workers = scenario, workers
        self.pool: ProcessPoolExecutor | None = None

    def rows(self, contender: Contender, seed: int, todo: list[int]):
        """Yield ``(index, row)`` for a baseline: in the workers where that pays, else in this process."""
        if self.parallel(contender, todo):
            if self.pool is None:
                self.pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                                initializer=_worker_init,
                                                initargs=(self.scenario.config.model_dump(mode="json"),))
            return self.pool.map(_baseline_job, [(contender.source, n, seed, contender.budget) for n in todo])
        return ((n, run_baseline(self.scenario, contender.source, n, seed, contender.budget)) for n in todo)

    def parallel(self, contender: Contender, todo: list[int]) -> bool:
        """Whether these contexts are planned in the workers (where that pays) or in this process."""
        return self.workers > 0 and len(todo) > 4 and contender.source not in ("random",)

    def __enter__(self) -> BaselinePool:
        return self

    def __exit__(self, *exc) -> None:
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)


def baseline_rows(contender: Contender, seed: int, todo: list[int], pool: BaselinePool):
    """Yield ``(index, row)`` for a baseline: the first context here, timed, and (where the rest will take more
    than :data:`ANNOUNCE_S`) how long the rest is expected to take, printed before they start."""
    if not todo:
        return
    first = run_baseline(pool.scenario, contender.source, todo[0], seed, contender.budget)
    yield todo[0], first
    rest = todo[1:]
    workers = pool.workers if pool.parallel(contender, rest) else 1
    expected = first["seconds"] * len(rest) / workers
    if expected > ANNOUNCE_S:
        print(f"evaluate: {contender.label} on {len(rest)} more contexts: about {duration(expected)} "
              f"({first['seconds']:.1f} s a plan, {workers} at a time); fewer --episodes or a smaller budget "
              "(NAME@CALLS) is quicker", file=sys.stderr, flush=True)
    yield from pool.rows(contender, seed, rest)
