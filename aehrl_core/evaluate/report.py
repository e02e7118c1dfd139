"""An evaluation's report: its format, each contender's summary over the contexts, and the machine it ran on."""

from __future__ import annotations

import os
import platform
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aehrl_core.domain.scenario import Scenario
from aehrl_core.evaluate.bound import bound_ratios
from aehrl_core.evaluate.contenders import Contender
from aehrl_core.evaluate.stats import mean_std

FORMAT = "aehrl-evaluation/1"
METRICS = ("expected", "normalised", "sampled", "makespan", "seconds")
#: per-context metrics only some contenders have: the scenario's upper bound (its hook), and a reference model's one
#: pass before its fallback to the reference's plan (its expected score, makespan, and 1 where it fell back)
OPTIONAL = ("bound", "decoded", "decoded_makespan", "fallback")


@dataclass
class ContenderResult:
    """One contender's summary and its metrics per context."""

    contender: Contender
    summary: dict[str, float]
    per_context: dict[str, list[float]] = field(default_factory=dict)


def build(scenario: Scenario, seed: int, episodes: int, results: list[ContenderResult]) -> dict[str, Any]:
    """The report of ``results`` on ``episodes`` contexts of the evaluation stream under ``seed``."""
    return {"format": FORMAT, "setting": scenario.name, "scenario": scenario.config.model_dump(mode="json"),
            "seed": seed, "episodes": episodes, "machine": machine(),
            "contenders": [{**r.contender.row(), "summary": r.summary, "per_context": r.per_context}
                           for r in results]}


def summarise(per_context: dict[str, list[float]]) -> dict[str, float]:
    """The report's summary of one contender; ``bound_mean`` and ``ratio_to_bound`` only where bounds are known,
    ``decoded_aps``, ``decoded_makespan_mean`` and ``fallback_share`` only for a reference model (its one pass
    before the fallback, and the share of contexts where its reference's plan was returned)."""
    aps, aps_std = mean_std(per_context["expected"])
    sampled, sampled_std = mean_std(per_context["sampled"])
    summary = {"aps": aps, "aps_std": aps_std, "normalised_mean": float(np.mean(per_context["normalised"])),
               "sampled_mean": sampled, "sampled_std": sampled_std,
               "makespan_mean": float(np.mean(per_context["makespan"])),
               "ms_per_plan": 1000.0 * float(np.mean(per_context["seconds"]))}
    bounds = per_context.get("bound")
    if bounds:
        summary["bound_mean"] = float(np.mean(bounds))
        ratios = bound_ratios(per_context["expected"], bounds)
        if ratios:
            summary["ratio_to_bound"] = float(np.mean(ratios))
    if per_context.get("decoded"):
        summary["decoded_aps"] = float(np.mean(per_context["decoded"]))
        summary["decoded_makespan_mean"] = float(np.mean(per_context["decoded_makespan"]))
        summary["fallback_share"] = float(np.mean(per_context["fallback"]))
    return summary


def machine() -> dict[str, Any]:
    """Where it ran: host, CPUs, processor, Python, the load average at the time."""
    return {"host": platform.node(), "cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
            "python": platform.python_version(), "load_average": round(os.getloadavg()[0], 2)}
