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
    / size. A reference model's rows also hold its one pass before the fallback to its reference's plan
    (:class:`~aehrl_core.planning.assign.PassTrace`): ``decoded``, ``decoded_makespan`` and ``fallback`` (1 where
    the reference's plan was returned)."""
    from aehrl_core.planning.assign import PassTrace, load_policy  # defers torch: the baseline workers import score_row

    policy = load_policy(contender.source, scenario=scenario)
    if todo:  # torch's first calls allocate and pick kernels: time plans after that warm-up
        policy.assign_many([scenario.context("evaluation", seed, todo[0])], contender.decoding, seed=seed)
    for start in range(0, len(todo), chunk):
        indices = todo[start:start + chunk]
        contexts = [scenario.context("evaluation", seed, n) for n in indices]
        t0 = time.perf_counter()
        plans, trace = policy.assign_with_trace(contexts, contender.decoding, seed=seed)
        per_plan = (time.perf_counter() - t0) / len(indices)
        for k, (n, context, plan) in enumerate(zip(indices, contexts, plans)):
            row = score_row(scenario, context, plan, seed, n, per_plan)
            if trace is not None and isinstance(passes := trace[k], PassTrace):
                row.update(decoded=passes.decoded.score, decoded_makespan=passes.decoded.makespan,
                           fallback=float(passes.fallback))
            yield n, row
