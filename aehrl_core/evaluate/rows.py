"""A context's row of an evaluation: its plan simulated in full (expected, normalised and one sampled score,
makespan, planning time, the scenario's upper bound); the learned contenders' rows, planned in batches.
"""

from __future__ import annotations

import time

from aehrl_core.domain.scenario import Scenario
from aehrl_core.domain.streams import sample_seed
from aehrl_core.evaluate.bound import upper_bound
from aehrl_core.evaluate.contenders import Contender


def score_row(scenario: Scenario, context, plan, seed: int, index: int, seconds: float) -> dict[str, float]:
    """``plan`` on evaluation context ``index`` simulated in full (one sampled score drawn from the evaluation's
    seed), with the ``seconds`` it took to plan and the scenario's upper bound there."""
    result = scenario.simulate(context, plan, seed=sample_seed(seed, index))
    return {"expected": result.expected, "normalised": result.normalised, "sampled": result.sampled,
            "makespan": result.makespan, "seconds": seconds, "bound": upper_bound(scenario, context)}


def learned_rows(contender: Contender, scenario: Scenario, seed: int, todo: list[int], chunk: int = 50):
    """Yield ``(index, row)``: plans decoded as the contender's decoding says, in batches; time per plan = batch time
    / size."""
    from aehrl_core.planning.assign import load_policy  # defers torch: the baseline workers import score_row

    policy = load_policy(contender.source, scenario=scenario)
    if todo:  # torch's first calls allocate and pick kernels: time plans after that warm-up
        policy.assign_many([scenario.context("evaluation", seed, todo[0])], contender.decoding, seed=seed)
    for start in range(0, len(todo), chunk):
        indices = todo[start:start + chunk]
        contexts = [scenario.context("evaluation", seed, n) for n in indices]
        t0 = time.perf_counter()
        plans = policy.assign_many(contexts, contender.decoding, seed=seed)
        per_plan = (time.perf_counter() - t0) / len(indices)
        for n, context, plan in zip(indices, contexts, plans):
            yield n, score_row(scenario, context, plan, seed, n, per_plan)
