"""``aehrl evaluate``: every contender on the same unseen contexts of the evaluation stream (docs/model.md §7).

Contenders are trained checkpoints (greedy decoding; ``--samples N`` adds a best-of-N row) and
registered baselines (``random`` is the paper's RA, with a fixed seed; ``local_search@8000`` sets a
search budget). Every plan is simulated in full: expected score (APS), normalised score, one sampled
score per context (the same draw seed for every contender on a context), makespan, the time
it took to plan, and the scenario's upper bound on any plan's score there (its optional
``upper_bound(context)`` hook; the summary's ``ratio_to_bound`` is score / bound averaged over the
contexts). Finished contexts are appended to ``OUT.parts/`` as they come, so an interrupted
evaluation resumes where it stopped.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from aehrl_core.config.scenario import load_scenario
from aehrl_core.domain.scenario import Scenario, ScenarioLike
from aehrl_core.errors import AehrlError
from aehrl_core.evaluate import parts, report
from aehrl_core.evaluate.contenders import Contender, resolve_contenders
from aehrl_core.evaluate.logging import log_evaluation
from aehrl_core.evaluate.pool import BaselinePool, baseline_rows
from aehrl_core.evaluate.rows import learned_rows
from aehrl_core.files import dump_data
from aehrl_core.signals import deferred_interrupts, raise_dropped_interrupt


def evaluate(specs: Sequence[str], scenario: ScenarioLike = "setting_a", *, episodes: int = 500, seed: int = 0,
             samples: int = 1, out: str | Path | None = None, workers: int | None = None,
             tracking: bool = True, tracking_uri: str | None = None, progress: bool = True) -> dict[str, Any]:
    """Evaluate contenders on ``episodes`` contexts ``("evaluation", seed, 0..)``; returns (and writes) the report."""
    scenario = load_scenario(scenario)
    if episodes < 2:
        raise AehrlError("--episodes must be at least 2 (standard deviations and t-tests need two)")
    contenders = resolve_contenders(specs, scenario.plugins, samples=samples)
    out = Path(out) if out else Path("evaluations") / f"{scenario.name}-seed{seed}-n{episodes}.json"
    workers = min(2, os.cpu_count() or 1) if workers is None else workers
    evaluation_id = parts.evaluation_id(out)
    with BaselinePool(scenario, workers) as pool:
        results = [_evaluate_contender(c, scenario, seed, episodes, out, pool, progress) for c in contenders]
    written = {**report.build(scenario, seed, episodes, results), "evaluation_id": evaluation_id}
    dump_data(written, out)
    if tracking:
        try:
            log_evaluation(written, out, scenario, tracking_uri)
        except BaseException:  # the report marks a finished and logged evaluation; a rerun rebuilds it from the parts
            out.unlink(missing_ok=True)
            raise
    with deferred_interrupts():  # a report beside parts would hand them to the next evaluation written here
        parts.remove_parts(out, [r.contender for r in results], scenario, seed)
    written["path"] = str(out)
    return written


def _evaluate_contender(contender: Contender, scenario: Scenario, seed: int, episodes: int, out: Path,
                        pool: BaselinePool, progress: bool) -> report.ContenderResult:
    """One contender on every context: the finished ones read back, the rest planned, each appended as it comes."""
    done = parts.parts_file(out, contender, scenario, seed)
    rows = parts.read_parts(done)
    todo = [n for n in range(episodes) if n not in rows]
    done.parent.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=episodes, initial=episodes - len(todo), desc=f"{contender.label:>18}", unit="ctx",
               disable=not progress, dynamic_ncols=True)
    with open(done, "a", encoding="utf-8") as fh:
        if contender.kind == "learned":
            stream = learned_rows(contender, scenario, seed, todo)
        else:
            stream = baseline_rows(contender, seed, todo, pool)
        for n, row in stream:
            rows[n] = row
            fh.write(json.dumps({"index": n, **row}) + "\n")
            fh.flush()
            bar.update(1)
            raise_dropped_interrupt()
    bar.close()
    per_context = {m: [rows[n][m] for n in range(episodes)] for m in report.METRICS}
    for m in report.OPTIONAL:  # none: no bound hook or no reference plan, or parts from before them
        values = [rows[n].get(m) for n in range(episodes)]
        if all(v is not None for v in values):
            per_context[m] = values
    return report.ContenderResult(contender, report.summarise(per_context), per_context)
