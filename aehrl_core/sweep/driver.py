"""``aehrl sweep``: a grid of cells as Ray tasks, tracked in one MLflow store, safe to interrupt.

Each cell (:class:`aehrl_core.config.sweep.Cell`) is one Ray task of one CPU that trains and
evaluates in its own folder and logs to the sweep's MLflow store; the driver only schedules,
shows progress and writes the comparison of each setting at the end.

Tracking: with a SQLite store the sweep starts one MLflow server on 127.0.0.1 over it and every
cell writes through that server (one writer process, no "database is locked" races); a server
URL (``http://...``) or another database is used as it is. Resume: a cell is done when its
evaluation run, tagged ``aehrl.sweep``/``aehrl.cell``, is FINISHED; a re-run skips it. Any other
cell continues from its folder (``train(resume=...)`` from ``checkpoint.pt``, the evaluation from
its parts). A failing cell is retried ``retries`` times by Ray, then reported; the others go on.
Ray and the MLflow server die with the driver: a guard (:mod:`aehrl_core.guard`) stops what the
driver started when the driver ends, even by SIGKILL.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from aehrl_core.config.sweep import Cell, SweepConfig, load_sweep, plan_cells
from aehrl_core.errors import AehrlError
from aehrl_core.pictures.training import learning_curves, run_curves
from aehrl_core.guard import start_guard, stop_guard, stop_last
from aehrl_core.signals import interrupt_on_sigterm, raise_dropped_interrupt
from aehrl_core.sweep.cell import REPORT, run_cell
from aehrl_core.tracking import (TAG_CELL, TAG_EPISODES, TAG_EVAL_SEED, TAG_KIND, TAG_SWEEP, Tracker, resolve_uri,
                                 start_server, stop_server)
from aehrl_core.train.run_folder import HISTORY


@dataclass
class CellOutcome:
    cell: str
    setting: str
    status: str  #: "finished", "done before" (a re-run skipped it) or "failed"
    error: str | None = None
    report: str | None = None
    train_run_id: str | None = None
    evaluation_run_ids: list[str] = field(default_factory=list)


@dataclass
class SweepResult:
    name: str
    out: Path
    cells: dict[str, CellOutcome]
    comparisons: dict[str, list[str]]  #: setting -> comparison files
    seconds: float

    @property
    def failed(self) -> list[CellOutcome]:
        return [c for c in self.cells.values() if c.status == "failed"]


def import_ray():
    """Ray, or a one-line error saying how to install it (it is an optional extra)."""
    try:
        import ray
    except ImportError as exc:
        raise AehrlError(f"aehrl sweep runs its cells on Ray, which is not installed ({exc}): "
                         "pip install -e '.[ray]'") from None
    return ray


def sweep(source: str | Path, *, address: str | None = None, max_concurrent: int | None = None,
          tracking_uri: str | None = None, out: str | Path | None = None, progress: bool = True) -> SweepResult:
    """Run every cell of a sweep file not done yet; see ``aehrl sweep --help`` and docs/scaling.md."""
    config, base = load_sweep(source, check_init=True)
    if max_concurrent is not None and max_concurrent < 1:
        raise AehrlError("--max-concurrent must be at least 1")
    uri = resolve_uri(tracking_uri)
    ray = import_ray()
    out = Path(out or config.out or Path("sweeps") / config.name).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cells = plan_cells(config, base=base, out=out, read_init=True)
    started = time.time()
    # a direct client even on SQLite: it only reads here, and it makes the experiment (if new) with its
    # artifacts in a plain folder that direct SQLite users (aehrl train, ...) can write too
    tracker = Tracker(uri)
    done = finished_cells(tracker, config.name, episodes=config.evaluation.episodes, seed=config.evaluation.seed)
    outcomes: dict[str, CellOutcome] = {}
    for cell in cells:
        if cell.id in done:
            train_id, eval_ids = done[cell.id]
            outcomes[cell.id] = CellOutcome(cell.id, cell.setting, "done before", train_run_id=train_id,
                                            evaluation_run_ids=eval_ids,
                                            report=_stored_report(tracker, cell, eval_ids[0], out))
    todo = [cell for cell in cells if cell.id not in outcomes]
    if todo:  # nothing left to run: no Ray, no server, just the report again
        outcomes.update(_on_ray(ray, config, todo, len(cells), uri, out, address=address,
                                max_concurrent=max_concurrent, progress=progress))
    outcomes = {cell.id: outcomes[cell.id] for cell in cells}
    comparisons = _compare(outcomes, out)
    for setting, picture in _curves(cells, outcomes, out).items():
        comparisons.setdefault(setting, []).append(picture)
    result = SweepResult(config.name, out, outcomes, comparisons, time.time() - started)
    summary = {"name": config.name, "seconds": round(result.seconds, 1), "tracking_uri": uri,
               "cells": {k: asdict(v) for k, v in outcomes.items()}, "comparisons": comparisons}
    (out / "sweep.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    return result


def _on_ray(ray, config: SweepConfig, todo: list[Cell], total: int, uri: str, out: Path, *, address: str | None,
            max_concurrent: int | None, progress: bool) -> dict[str, CellOutcome]:
    """Start what the cells need (Ray, a tracking server for SQLite), run them, stop it all again."""
    guard = start_guard()
    server = starting = None
    own_ray = False
    with interrupt_on_sigterm():  # SIGTERM ends the driver like Ctrl-C: cells cancelled, Ray and the server stopped
        pool = ThreadPoolExecutor(1)
        try:
            if uri.startswith("sqlite:"):  # the tracking server starts while Ray does
                starting = pool.submit(start_server, uri, log=out / "mlflow-server.log")
            if not ray.is_initialized():
                ray.init(address=address or "local", num_cpus=None if address else os.cpu_count(),
                         include_dashboard=False, log_to_driver=False)
                own_ray = True
            server, cell_uri = starting.result() if starting is not None else (None, uri)
            if server is not None:
                stop_last(guard, server.pid)
            nodes = [n for n in ray.nodes() if n.get("Alive")]
            if server is not None and len(nodes) > 1:
                raise AehrlError(f"a Ray cluster of {len(nodes)} nodes cannot reach a tracking server on 127.0.0.1: "
                                 "start an MLflow server the nodes can reach and pass --tracking-uri http://HOST:PORT "
                                 "(docs/scaling.md)")
            limit = max_concurrent or max(1, int(ray.cluster_resources().get("CPU", 1)))
            return _run(ray, config, todo, total, cell_uri, out, limit, progress)
        finally:
            if own_ray:
                ray.shutdown()
            if server is None and starting is not None and starting.exception() is None:
                server = starting.result()[0]  # Ray failed to start while the server did
            pool.shutdown()
            if server is not None:
                stop_server(server)
            stop_guard(guard)


def _run(ray, config: SweepConfig, todo: list[Cell], total: int, uri: str, out: Path, limit: int, progress: bool
         ) -> dict[str, CellOutcome]:
    """The cells as Ray tasks, at most ``limit`` at once; a failed cell is reported, the others go on."""
    outcomes: dict[str, CellOutcome] = {}
    # baseline cells first: a search baseline is the longest single cell, so it overlaps the trainings
    # instead of running alone at the end (sorted is stable: the grid's order otherwise)
    queue = deque(sorted(todo, key=lambda cell: cell.kind == "train"))
    task = ray.remote(run_cell)
    pending: dict[Any, Cell] = {}
    failed = 0
    bar = tqdm(total=total, initial=total - len(queue), desc=f"sweep {config.name}", unit="cell",
               disable=not progress, dynamic_ncols=True, file=sys.stderr)
    shown = ""
    try:
        while queue or pending:
            raise_dropped_interrupt()
            while queue and len(pending) < limit:
                cell = queue.popleft()
                options = {"num_cpus": 1, "max_retries": config.retries, "retry_exceptions": True,
                           "name": f"cell {cell.id}"}
                pending[task.options(**options).remote(cell, uri, config.name)] = cell
            if (status := f"running {len(pending)}, failed {failed}") != shown:  # a log gets a line per change
                bar.set_postfix_str(shown := status, refresh=True)
            # a timeout, so the driver returns to Python every second and Ctrl-C / SIGTERM land promptly
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
            for ref in ready:
                cell = pending.pop(ref)
                try:
                    value = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 -- reported per cell; the others go on
                    failed += 1
                    outcomes[cell.id] = CellOutcome(cell.id, cell.setting, "failed", error=_one_line(exc))
                    Path(cell.out).mkdir(parents=True, exist_ok=True)
                    (Path(cell.out) / "error.txt").write_text(_plain(str(exc)) + "\n", encoding="utf-8")
                else:
                    report = _write_report(out, cell, value["report"])
                    outcomes[cell.id] = CellOutcome(cell.id, cell.setting, "finished", report=str(report),
                                                    train_run_id=value["train_run_id"],
                                                    evaluation_run_ids=value["evaluation_run_ids"])
                bar.update(1)
        bar.set_postfix_str(f"running 0, failed {failed}", refresh=True)
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        bar.close()
    return outcomes


def finished_cells(tracker, sweep_name: str, *, episodes: int, seed: int) -> dict[str, tuple[str | None, list[str]]]:
    """``cell id -> (training run id, evaluation run ids)`` of the cells whose evaluation run is FINISHED."""
    runs = tracker.search_runs(f"tags.`{TAG_SWEEP}` = '{sweep_name}'")
    evaluations: dict[str, list[str]] = {}
    trained: dict[str, str] = {}
    for run in runs:
        tags, cell = run.data.tags, run.data.tags.get(TAG_CELL)
        if tags.get(TAG_KIND) == "train":
            trained[cell] = run.info.run_id
        elif (tags.get(TAG_KIND) == "evaluation" and run.info.status == "FINISHED"
              and tags.get(TAG_EPISODES) == str(episodes) and tags.get(TAG_EVAL_SEED) == str(seed)):
            evaluations.setdefault(cell, []).append(run.info.run_id)
    return {cell: (trained.get(cell), ids) for cell, ids in evaluations.items()}


def _write_report(out: Path, cell: Cell, report: dict[str, Any]) -> Path:
    path = out / "reports" / cell.setting / f"{cell.id}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report) + "\n", encoding="utf-8")
    return path


def _stored_report(tracker, cell: Cell, run_id: str, out: Path) -> str | None:
    """A done cell's report: the sweep's copy, the cell's own, or the one logged with its evaluation run."""
    path = out / "reports" / cell.setting / f"{cell.id}.json"
    if path.is_file():
        return str(path)
    own = Path(cell.out) / REPORT
    if own.is_file():
        return str(_write_report(out, cell, json.loads(own.read_text())))
    try:
        with tempfile.TemporaryDirectory() as tmp:
            got = tracker.download_artifact(run_id, REPORT, tmp)
            return str(_write_report(out, cell, json.loads(got.read_text())))
    except Exception:  # noqa: BLE001 -- the comparison goes without it; the summary says so
        return None


def _compare(outcomes: dict[str, CellOutcome], out: Path) -> dict[str, list[str]]:
    from aehrl_core.evaluate.compare import compare  # defers scipy (evaluate.stats) to the end of the sweep

    by_setting: dict[str, list[str]] = {}
    for outcome in outcomes.values():
        if outcome.report:
            by_setting.setdefault(outcome.setting, []).append(outcome.report)
    return {setting: compare(paths, out / "compare" / setting)[setting]["files"]
            for setting, paths in by_setting.items()}


def _curves(cells: list[Cell], outcomes: dict[str, CellOutcome], out: Path) -> dict[str, str]:
    """Per setting, the finished training cells' learning curves (seeds as bands): ``compare/<setting>/curves.png``."""
    models = [Path(c.out) / "model" for c in cells if c.kind == "train" and outcomes[c.id].status != "failed"]
    trained = [str(m) for m in models if (m / HISTORY).is_file()]  # a folder deleted since: left out
    return {setting: str(learning_curves(runs, out / "compare" / setting / "curves.png",
                                               title=f"{setting}: validation score over training").path)
            for setting, runs in run_curves(trained).items()
            if any(run["points"] for run in runs)}


def _plain(text: str) -> str:
    """Ray's error text without its terminal colours."""
    return re.sub(r"\x1b\[[0-9;]*m", "", text)


def _one_line(exc: BaseException) -> str:
    """A failed cell's error in one line: the cell's own exception, not Ray's wrapper and traceback."""
    cause = getattr(exc, "cause", None) or exc
    text = str(cause) if isinstance(cause, AehrlError) else f"{type(cause).__name__}: {cause}"
    text = " ".join(_plain(text).split())
    return text if len(text) <= 400 else text[:397] + "..."
