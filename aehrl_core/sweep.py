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
import shutil
import signal
import sys
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aehrl_core.config.scenario import rebuild_scenario
from aehrl_core.config.sweep import Cell, SweepConfig, load_sweep, plan_cells
from aehrl_core.domain.scenario import Scenario
from aehrl_core.errors import AehrlError
from aehrl_core.guard import start_guard, stop_guard, stop_last

if TYPE_CHECKING:
    from aehrl_core.plugins import Plugins

TAG_SWEEP, TAG_CELL = "aehrl.sweep", "aehrl.cell"
REPORT = "evaluation.json"
TRAINED = "trained.json"  #: written in a cell's folder once its training run is finished and tagged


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


# --- inside a Ray task --------------------------------------------------------------------------------

def run_cell(cell: Cell, tracking_uri: str, sweep_name: str) -> dict[str, Any]:
    """Train (or resume) and evaluate one cell; returns its evaluation report and run ids."""
    from aehrl_core.evaluate.logging import log_evaluation
    from aehrl_core.evaluate.runner import evaluate
    from aehrl_core.plugins import default_plugins
    from aehrl_core.tracking import Tracker

    plugins = default_plugins()
    scenario = rebuild_scenario(cell.scenario, plugins)
    out = Path(cell.out)
    out.mkdir(parents=True, exist_ok=True)
    tags = {TAG_SWEEP: sweep_name, TAG_CELL: cell.id}
    train_run_id = _train_cell(cell, scenario, tracking_uri, tags, plugins) if cell.kind == "train" else None
    spec = str(out / "model") if cell.kind == "train" else cell.baseline
    path = out / REPORT
    report = _finished_report(path, cell, spec) or evaluate(
        [spec], scenario, episodes=cell.episodes, seed=cell.eval_seed, out=path, workers=0, tracking=False,
        progress=False)
    report.pop("path", None)
    ids = log_evaluation(report, path, scenario, tracking_uri)
    tracker = Tracker(tracking_uri)
    for run_id in ids:  # last: a cell counts as done once its evaluation run carries these tags
        tracker.run_id = run_id
        tracker.set_tags(tags)
    return {"report": report, "train_run_id": train_run_id, "evaluation_run_ids": ids}


def _train_cell(cell: Cell, scenario: Scenario, tracking_uri: str, tags: dict[str, str], plugins: Plugins
                ) -> str | None:
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.config.loader import parse_text
    from aehrl_core.tracking import Tracker
    from aehrl_core.train import checkpoint as ck
    from aehrl_core.train.run import train

    out = Path(cell.out)
    model, trained = out / "model", out / TRAINED
    if trained.is_file():
        return json.loads(trained.read_text())["run_id"]
    common = {"iterations": cell.iterations, "tracking_uri": tracking_uri, "overrides": cell.trainer,
              "progress": False}
    if (model / ck.STATE).is_file():
        result = train(resume=model, **common)
    else:
        if model.exists():  # stopped before its first checkpoint: start again, drop the run it had begun
            _discard(model, out, tracking_uri)
        hierarchy = load_hierarchy(parse_text(cell.hierarchy_text, cell.hierarchy), plugins=plugins)
        if hierarchy.trainer.type != cell.trainer_type:
            raise AehrlError(f"{cell.hierarchy}: trains with '{hierarchy.trainer.type}', the sweep's trainer "
                             f"overrides are for '{cell.trainer_type}'")
        result = train(hierarchy, scenario, seed=cell.seed, out=model, **common)
    tracker = Tracker(tracking_uri)
    tracker.run_id = result.run_id
    tracker.set_tags(tags)
    trained.write_text(json.dumps({"run_id": result.run_id, "iterations": result.iterations}) + "\n")
    return result.run_id


def _discard(model: Path, out: Path, tracking_uri: str) -> None:
    from aehrl_core.tracking import Tracker
    from aehrl_core.train import checkpoint as ck

    try:
        run_id = (ck.load_meta(model).get("tracking") or {}).get("run_id")
    except Exception:  # noqa: BLE001 -- a half-written folder: nothing to drop
        run_id = None
    if run_id:
        try:
            Tracker(tracking_uri).client.delete_run(run_id)
        except Exception:  # noqa: BLE001 -- not in this store (or gone already)
            pass
    shutil.rmtree(model)
    (out / REPORT).unlink(missing_ok=True)
    shutil.rmtree(out / f"{REPORT}.parts", ignore_errors=True)


def _finished_report(path: Path, cell: Cell, spec: str) -> dict[str, Any] | None:
    """An earlier attempt's complete report of this cell (it was stopped while logging), else None."""
    from aehrl_core.evaluate.runner import FORMAT

    if not path.is_file() or path.with_name(path.name + ".parts").exists():
        return None
    try:
        report = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    same = (report.get("format") == FORMAT and report.get("episodes") == cell.episodes
            and report.get("seed") == cell.eval_seed and len(report.get("contenders", [])) == 1
            and report["contenders"][0]["source"] == spec)
    return report if same else None


# --- the driver ---------------------------------------------------------------------------------------

def sweep(source: str | Path, *, address: str | None = None, max_concurrent: int | None = None,
          tracking_uri: str | None = None, out: str | Path | None = None, progress: bool = True) -> SweepResult:
    """Run every cell of a sweep file not done yet; see ``aehrl sweep --help`` and docs/scaling.md."""
    from aehrl_core.tracking import Tracker, resolve_uri

    config, base = load_sweep(source)
    if max_concurrent is not None and max_concurrent < 1:
        raise AehrlError("--max-concurrent must be at least 1")
    uri = resolve_uri(tracking_uri)
    ray = import_ray()
    out = Path(out or config.out or Path("sweeps") / config.name).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cells = plan_cells(config, base=base, out=out)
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
    result = SweepResult(config.name, out, outcomes, comparisons, time.time() - started)
    summary = {"name": config.name, "seconds": round(result.seconds, 1), "tracking_uri": uri,
               "cells": {k: asdict(v) for k, v in outcomes.items()}, "comparisons": comparisons}
    (out / "sweep.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    return result


def _on_ray(ray, config: SweepConfig, todo: list[Cell], total: int, uri: str, out: Path, *, address: str | None,
            max_concurrent: int | None, progress: bool) -> dict[str, CellOutcome]:
    """Start what the cells need (Ray, a tracking server for SQLite), run them, stop it all again."""
    from concurrent.futures import ThreadPoolExecutor

    from aehrl_core.tracking import start_server, stop_server

    guard = start_guard()
    server = starting = None
    own_ray = False
    restore = _sigterm_as_interrupt()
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
        restore()


def _run(ray, config: SweepConfig, todo: list[Cell], total: int, uri: str, out: Path, limit: int, progress: bool
         ) -> dict[str, CellOutcome]:
    """The cells as Ray tasks, at most ``limit`` at once; a failed cell is reported, the others go on."""
    from tqdm import tqdm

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
    runs, token = [], None
    while True:
        page = tracker.client.search_runs([tracker.experiment_id], f"tags.`{TAG_SWEEP}` = '{sweep_name}'",
                                          max_results=1000, page_token=token)
        runs.extend(page)
        token = page.token
        if not token:
            break
    evaluations: dict[str, list[str]] = {}
    trained: dict[str, str] = {}
    for run in runs:
        tags, cell = run.data.tags, run.data.tags.get(TAG_CELL)
        if tags.get("aehrl.kind") == "train":
            trained[cell] = run.info.run_id
        elif (tags.get("aehrl.kind") == "evaluation" and run.info.status == "FINISHED"
              and tags.get("aehrl.episodes") == str(episodes) and tags.get("aehrl.eval_seed") == str(seed)):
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
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            got = tracker.client.download_artifacts(run_id, REPORT, tmp)
            return str(_write_report(out, cell, json.loads(Path(got).read_text())))
    except Exception:  # noqa: BLE001 -- the comparison goes without it; the summary says so
        return None


def _compare(outcomes: dict[str, CellOutcome], out: Path) -> dict[str, list[str]]:
    from aehrl_core.evaluate.compare import compare

    by_setting: dict[str, list[str]] = {}
    for outcome in outcomes.values():
        if outcome.report:
            by_setting.setdefault(outcome.setting, []).append(outcome.report)
    return {setting: compare(paths, out / "compare" / setting)[setting]["files"]
            for setting, paths in by_setting.items()}


def _plain(text: str) -> str:
    """Ray's error text without its terminal colours."""
    import re

    return re.sub(r"\x1b\[[0-9;]*m", "", text)


def _one_line(exc: BaseException) -> str:
    """A failed cell's error in one line: the cell's own exception, not Ray's wrapper and traceback."""
    cause = getattr(exc, "cause", None) or exc
    text = str(cause) if isinstance(cause, AehrlError) else f"{type(cause).__name__}: {cause}"
    text = " ".join(_plain(text).split())
    return text if len(text) <= 400 else text[:397] + "..."


def _sigterm_as_interrupt():
    """SIGTERM ends the driver like Ctrl-C (cells cancelled, Ray and the server stopped); returns the undo."""
    if os.name != "posix" or not _main_thread():
        return lambda: None

    def interrupt(signum, frame):  # noqa: ARG001 -- signal handler signature
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    return lambda: signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()
