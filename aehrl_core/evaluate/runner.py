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

import hashlib
import json
import multiprocessing
import os
import platform
import sys
import time
import uuid
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from aehrl_core.config.scenario import load_scenario, rebuild_scenario
from aehrl_core.domain.scenario import Scenario, ScenarioLike
from aehrl_core.domain.streams import plan_seed, sample_seed
from aehrl_core.errors import AehrlError
from aehrl_core.evaluate.bound import bound_ratios, upper_bound
from aehrl_core.evaluate.logging import log_evaluation
from aehrl_core.evaluate.stats import mean_std
from aehrl_core.files import atomic_write, dump_data
from aehrl_core.planning.planners import is_bare_name, planner_folder
from aehrl_core.plugins import default_plugins, nearest
from aehrl_core.signals import deferred_interrupts, raise_dropped_interrupt

FORMAT = "aehrl-evaluation/1"
LABELS = {"random": "RA"}
METRICS = ("expected", "normalised", "sampled", "makespan", "seconds")
ID_FILE = "evaluation_id"  #: in ``OUT.parts/``: the id of the evaluation those parts belong to
ANNOUNCE_S = 60.0  #: a contender expected to take longer than this says so before it goes on


@dataclass
class Contender:
    label: str
    kind: str  #: "learned" or "baseline"
    source: str  #: checkpoint directory or baseline name
    budget: int | None = None
    samples: int = 1
    train_run_id: str | None = None
    setting: str | None = None  #: what a learned model was trained on
    augment: int = 1  #: copies of each context decoded (learned contenders, ``+augK``)
    polish: int = 0  #: local-search simulations from the best learned plan (``+polishCALLS``)
    passes: int | None = None  #: a reference model's decodings (``+passesK``; None: its hierarchy's)
    best: bool = False  #: a reference model keeps its reference where that scores more (``+best``)
    search: int = 0  #: simulations of the search the policy guides (``+search@CALLS``; 0: none)

    def key(self, scenario_name: str, seed: int) -> str:
        extra = [self.augment, self.polish] if (self.augment, self.polish) != (1, 0) else []
        if (self.passes, self.best) != (None, False):  # (earlier contenders keep their keys)
            extra = [self.augment, self.polish, self.passes, self.best]
        if self.search:
            extra = [self.augment, self.polish, self.passes, self.best, self.search]
        text = json.dumps([self.label, self.kind, str(Path(self.source).resolve()) if self.kind == "learned"
                           else self.source, self.budget, self.samples, scenario_name, seed, *extra])
        return hashlib.sha1(text.encode()).hexdigest()[:16]


@dataclass
class ContenderResult:
    contender: Contender
    summary: dict[str, float]
    per_context: dict[str, list[float]] = field(default_factory=dict)


def resolve_contenders(specs: Sequence[str], plugins, *, samples: int = 1) -> list[Contender]:
    """Checkpoint directories, shipped planners' names (``wp1``; a checkpoint on disk of that name wins) and
    baseline names (``NAME`` or ``NAME@BUDGET``) as contenders.

    A checkpoint directory may carry test-time settings (docs/results.md): ``RUN+aug8+samples4+polish1000``
    decodes 8 copies of each context, 4 plans each, and polishes the best with 1000 simulations.
    """
    # the baseline pool's spawned workers import this module: they never load torch
    from aehrl_core.planning.assign import parse_contender  # defers torch
    from aehrl_core.train import checkpoint as ck  # defers torch

    out: list[Contender] = []
    given: dict[str, int] = {}
    for n, entry in enumerate(specs, 1):
        if (first := given.setdefault(os.path.normpath(entry), n)) != n:
            raise AehrlError(f"'{entry}' is listed twice (contenders {first} and {n}): each contender is evaluated once")
        named = parse_contender(entry) if "+" in Path(entry).name else None
        run = named.run if named else entry
        # a shipped planner's name, unless a checkpoint on disk has it
        shipped = planner_folder(run, plugins.planners) if run in plugins.planners else None
        path = shipped or Path(run)
        if (path / ck.META).is_file():
            meta = ck.load_meta(path)
            # a shipped planner's training run is in the store it was trained with, not this one
            run_id = None if shipped else (meta.get("tracking") or {}).get("run_id")
            model = meta["model"] + ("-shipped" if shipped else "")  # beside a model trained here of that name
            if named is not None:
                suffix = entry[len(named.run):]
                out.append(Contender(model + suffix, "learned", str(path), samples=named.samples,
                                     train_run_id=run_id, setting=meta.get("setting"), augment=named.augment,
                                     polish=named.polish, passes=named.passes, best=named.best,
                                     search=named.search))
                continue
            base = Contender(model, "learned", str(path), train_run_id=run_id, setting=meta.get("setting"))
            out.append(base)
            if samples > 1:
                out.append(Contender(f"{model} best-of-{samples}", "learned", str(path), samples=samples,
                                     train_run_id=run_id, setting=meta.get("setting")))
            continue
        if named is not None and is_bare_name(named.run):  # settings follow a checkpoint or a planner, no baseline
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a shipped planner: "
                             f"{plugins.planners.problem(named.run)}")
        name, _, budget = entry.partition("@")
        if problem := plugins.baselines.problem(name):
            hint = "" if path.suffix or "/" not in entry else f" ({entry} is not a checkpoint directory)"
            if is_bare_name(name) and (planners := plugins.planners.names()):
                baselines = plugins.baselines.names()
                problem = (f"unknown planner or baseline '{name}'{nearest(name, planners + baselines)} "
                           f"(planners: {', '.join(sorted(planners))}; baselines: {', '.join(sorted(baselines))})")
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a baseline nor a shipped planner: "
                             f"{problem}{hint}")
        if budget and (not budget.isdigit() or int(budget) < 1):
            raise AehrlError(f"'{entry}': the budget after @ must be a whole number of simulator calls, at least 1")
        label = LABELS.get(name, name) + (f"@{budget}" if budget else "")
        out.append(Contender(label, "baseline", name, budget=int(budget) if budget else None))
    seen: dict[str, int] = {}
    for c in out:  # two checkpoints of one model (seeds): keep both, tell them apart
        seen[c.label] = seen.get(c.label, 0) + 1
        if seen[c.label] > 1:
            c.label = f"{c.label} ({Path(c.source).name})"
    return out


_W: dict[str, Any] = {}


def _worker_init(config: dict) -> None:
    _W["scenario"] = rebuild_scenario(config, default_plugins())


def _run_baseline(scenario: Scenario, name: str, index: int, seed: int, budget: int | None) -> dict[str, float]:
    context = scenario.context("evaluation", seed, index)
    t0 = time.perf_counter()
    plan = scenario.plugins.baselines.get(name)(scenario, context, seed=plan_seed(seed, index), budget=budget)
    seconds = time.perf_counter() - t0
    return _score(scenario, context, plan, seed, index, seconds)


def _baseline_job(args) -> tuple[int, dict[str, float]]:
    name, index, seed, budget = args
    return index, _run_baseline(_W["scenario"], name, index, seed, budget)


def _score(scenario: Scenario, context, plan, seed: int, index: int, seconds: float) -> dict[str, float]:
    result = scenario.simulate(context, plan, seed=sample_seed(seed, index))
    return {"expected": result.expected, "normalised": result.normalised, "sampled": result.sampled,
            "makespan": result.makespan, "seconds": seconds, "bound": upper_bound(scenario, context)}


def _learned_rows(contender: Contender, scenario: Scenario, seed: int, todo: list[int], chunk: int = 50):
    """Yield ``(index, row)``: greedy (or best-of-N) plans decoded in batches; time per plan = batch time / size."""
    from aehrl_core.planning.assign import load_policy  # defers torch: see resolve_contenders

    policy = load_policy(contender.source, scenario=scenario)
    settings = {"samples": contender.samples, "seed": seed, "augment": contender.augment, "polish": contender.polish,
                "passes": contender.passes, "best": contender.best, "search": contender.search}
    if todo:  # torch's first calls allocate and pick kernels: time plans after that warm-up
        policy.assign_many([scenario.context("evaluation", seed, todo[0])], **settings)
    for start in range(0, len(todo), chunk):
        indices = todo[start:start + chunk]
        contexts = [scenario.context("evaluation", seed, n) for n in indices]
        t0 = time.perf_counter()
        plans = policy.assign_many(contexts, **settings)
        per_plan = (time.perf_counter() - t0) / len(indices)
        for n, context, plan in zip(indices, contexts, plans):
            yield n, _score(scenario, context, plan, seed, n, per_plan)


def _parts_file(out: Path, contender: Contender, scenario: Scenario, seed: int) -> Path:
    return _parts_folder(out) / f"{contender.key(scenario.name, seed)}.jsonl"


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
    evaluation_id = _evaluation_id(out)
    with _BaselinePool(scenario, workers) as pool:
        results = [_evaluate_contender(c, scenario, seed, episodes, out, pool, progress) for c in contenders]
    report = {**_report(scenario, seed, episodes, results), "evaluation_id": evaluation_id}
    dump_data(report, out)
    if tracking:
        try:
            log_evaluation(report, out, scenario, tracking_uri)
        except BaseException:  # the report marks a finished and logged evaluation; a rerun rebuilds it from the parts
            out.unlink(missing_ok=True)
            raise
    with deferred_interrupts():  # a report beside parts would hand them to the next evaluation written here
        _remove_parts(out, results, scenario, seed)
    report["path"] = str(out)
    return report


def _parts_folder(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _evaluation_id(out: Path) -> str:
    """This evaluation's id, kept in its parts folder while it is unfinished: a resumed evaluation has the id
    it began with, so its MLflow runs are found again (:func:`aehrl_core.evaluate.logging.log_evaluation`)."""
    path = _parts_folder(out) / ID_FILE
    if path.is_file() and (text := path.read_text(encoding="utf-8").strip()):
        return text
    made = uuid.uuid4().hex
    atomic_write(path, lambda tmp: Path(tmp).write_text(made + "\n", encoding="utf-8"))
    return made


class _BaselinePool:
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
        return ((n, _run_baseline(self.scenario, contender.source, n, seed, contender.budget)) for n in todo)

    def parallel(self, contender: Contender, todo: list[int]) -> bool:
        """Whether these contexts are planned in the workers (where that pays) or in this process."""
        return self.workers > 0 and len(todo) > 4 and contender.source not in ("random",)

    def __enter__(self) -> _BaselinePool:
        return self

    def __exit__(self, *exc) -> None:
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)


def _baseline_rows(contender: Contender, seed: int, todo: list[int], pool: _BaselinePool):
    """Yield ``(index, row)`` for a baseline: the first context here, timed, and (where the rest will take more
    than :data:`ANNOUNCE_S`) how long the rest is expected to take, printed before they start."""
    if not todo:
        return
    first = _run_baseline(pool.scenario, contender.source, todo[0], seed, contender.budget)
    yield todo[0], first
    rest = todo[1:]
    workers = pool.workers if pool.parallel(contender, rest) else 1
    expected = first["seconds"] * len(rest) / workers
    if expected > ANNOUNCE_S:
        print(f"evaluate: {contender.label} on {len(rest)} more contexts: about {_duration(expected)} "
              f"({first['seconds']:.1f} s a plan, {workers} at a time); fewer --episodes or a smaller budget "
              "(NAME@CALLS) is quicker", file=sys.stderr, flush=True)
    yield from pool.rows(contender, seed, rest)


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min" if seconds < 7200 \
        else f"{seconds / 3600:.1f} h"


def _read_parts(parts: Path) -> dict[int, dict[str, float]]:
    """The rows of the contexts an earlier, interrupted evaluation finished, by context index."""
    rows: dict[int, dict[str, float]] = {}
    if parts.exists():
        for line in parts.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                rows[row.pop("index")] = row
    return rows


def _evaluate_contender(contender: Contender, scenario: Scenario, seed: int, episodes: int, out: Path,
                        pool: _BaselinePool, progress: bool) -> ContenderResult:
    """One contender on every context: the finished ones read back, the rest planned, each appended as it comes."""
    parts = _parts_file(out, contender, scenario, seed)
    rows = _read_parts(parts)
    todo = [n for n in range(episodes) if n not in rows]
    parts.parent.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=episodes, initial=episodes - len(todo), desc=f"{contender.label:>18}", unit="ctx",
               disable=not progress, dynamic_ncols=True)
    with open(parts, "a", encoding="utf-8") as fh:
        if contender.kind == "learned":
            stream = _learned_rows(contender, scenario, seed, todo)
        else:
            stream = _baseline_rows(contender, seed, todo, pool)
        for n, row in stream:
            rows[n] = row
            fh.write(json.dumps({"index": n, **row}) + "\n")
            fh.flush()
            bar.update(1)
            raise_dropped_interrupt()
    bar.close()
    per_context = {m: [rows[n][m] for n in range(episodes)] for m in METRICS}
    bounds = [rows[n].get("bound") for n in range(episodes)]  # none: no hook, or parts from before it
    if all(b is not None for b in bounds):
        per_context["bound"] = bounds
    return ContenderResult(contender, summarise(per_context), per_context)


def _report(scenario: Scenario, seed: int, episodes: int, results: list[ContenderResult]) -> dict[str, Any]:
    return {"format": FORMAT, "setting": scenario.name, "scenario": scenario.config.model_dump(mode="json"),
            "seed": seed, "episodes": episodes, "machine": machine(),
            "contenders": [{**asdict(r.contender), "summary": r.summary, "per_context": r.per_context}
                           for r in results]}


def _remove_parts(out: Path, results: list[ContenderResult], scenario: Scenario, seed: int) -> None:
    """The finished report replaces the contenders' parts files (and their folder, once empty)."""
    for r in results:
        _parts_file(out, r.contender, scenario, seed).unlink(missing_ok=True)
    (_parts_folder(out) / ID_FILE).unlink(missing_ok=True)
    try:
        _parts_folder(out).rmdir()
    except OSError:
        pass


def summarise(per_context: dict[str, list[float]]) -> dict[str, float]:
    """The report's summary of one contender; ``bound_mean`` and ``ratio_to_bound`` only where bounds are known."""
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
    return summary


def machine() -> dict[str, Any]:
    return {"host": platform.node(), "cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
            "python": platform.python_version(), "load_average": round(os.getloadavg()[0], 2)}
