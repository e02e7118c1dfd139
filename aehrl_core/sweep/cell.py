"""One cell of a sweep, run as a Ray task of one CPU: train (or resume) a hierarchy and evaluate it, or
evaluate a baseline, in the cell's own folder, logging to the sweep's MLflow store (see :mod:`.driver`)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.config.loader import parse_text
from aehrl_core.config.scenario import rebuild_scenario
from aehrl_core.config.sweep import Cell
from aehrl_core.domain.scenario import Scenario
from aehrl_core.errors import AehrlError
from aehrl_core.evaluate.logging import log_evaluation
from aehrl_core.evaluate.report import FORMAT
from aehrl_core.evaluate.runner import evaluate
from aehrl_core.plugins import Plugins, default_plugins
from aehrl_core.tracking import TAG_CELL, TAG_SWEEP, Tracker
from aehrl_core.train import run_folder as rf

REPORT = "evaluation.json"
TRAINED = "trained.json"  #: written in a cell's folder once its training run is finished and tagged


def run_cell(cell: Cell, tracking_uri: str, sweep_name: str) -> dict[str, Any]:
    """Train (or resume) and evaluate one cell; returns its evaluation report and run ids."""
    plugins = default_plugins()
    scenario = rebuild_scenario(cell.scenario, plugins)
    out = Path(cell.out)
    out.mkdir(parents=True, exist_ok=True)
    tags = {TAG_SWEEP: sweep_name, TAG_CELL: cell.id}
    train_run_id = _train_cell(cell, scenario, tracking_uri, tags, plugins) if cell.kind == "train" else None
    contender = str(out / "model") if cell.kind == "train" else cell.baseline
    path = out / REPORT
    report = _finished_report(path, cell, contender) or evaluate(
        [contender], scenario, episodes=cell.episodes, seed=cell.eval_seed, out=path, workers=0, tracking=False,
        progress=False)
    report.pop("path", None)
    ids = log_evaluation(report, path, scenario, tracking_uri, pictures=cell.pictures)
    tracker = Tracker(tracking_uri)
    for run_id in ids:  # last: a cell counts as done once its evaluation run carries these tags
        tracker.set_tags(tags, run_id)
    return {"report": report, "train_run_id": train_run_id, "evaluation_run_ids": ids}


def _train_cell(cell: Cell, scenario: Scenario, tracking_uri: str, tags: dict[str, str], plugins: Plugins
                ) -> str | None:
    from aehrl_core.train.run import train  # defers torch: a baseline cell never loads it

    out = Path(cell.out)
    model, trained = out / "model", out / TRAINED
    if trained.is_file():
        return json.loads(trained.read_text())["run_id"]
    common = {"iterations": cell.iterations, "tracking_uri": tracking_uri, "overrides": cell.trainer,
              "progress": False}
    if (model / rf.STATE).is_file():
        result = train(resume=model, **common)
    else:
        if model.exists():  # stopped before its first checkpoint: start again, drop the run it had begun
            _discard(model, out, tracking_uri)
        hierarchy = load_hierarchy(parse_text(cell.hierarchy_text, cell.hierarchy), plugins=plugins)
        if hierarchy.trainer.type != cell.trainer_type:
            raise AehrlError(f"{cell.hierarchy}: trains with '{hierarchy.trainer.type}', the sweep's trainer "
                             f"overrides are for '{cell.trainer_type}'")
        result = train(hierarchy, scenario, seed=cell.seed, out=model, init=_init(cell, out), **common)
    Tracker(tracking_uri).set_tags(tags, result.run_id)
    trained.write_text(json.dumps({"run_id": result.run_id, "iterations": result.iterations}) + "\n")
    return result.run_id


def _init(cell: Cell, out: Path) -> Path | None:
    """The run the cell starts from, its files written under the cell's folder (``init/``), or None."""
    if not cell.init_files:
        return None
    folder = out / "init"
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in cell.init_files.items():
        (folder / name).write_bytes(data)
    return folder


def _discard(model: Path, out: Path, tracking_uri: str) -> None:
    try:
        run_id = (rf.load_meta(model).get("tracking") or {}).get("run_id")
    except Exception:  # noqa: BLE001 -- a half-written folder: nothing to drop
        run_id = None
    if run_id:
        try:
            Tracker(tracking_uri).delete_run(run_id)
        except Exception:  # noqa: BLE001 -- not in this store (or gone already)
            pass
    shutil.rmtree(model)
    (out / REPORT).unlink(missing_ok=True)
    shutil.rmtree(out / f"{REPORT}.parts", ignore_errors=True)


def _finished_report(path: Path, cell: Cell, contender: str) -> dict[str, Any] | None:
    """An earlier attempt's complete report of this cell (it was stopped while logging), else None."""
    if not path.is_file() or path.with_name(path.name + ".parts").exists():
        return None
    try:
        report = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    same = (report.get("format") == FORMAT and report.get("episodes") == cell.episodes
            and report.get("seed") == cell.eval_seed and len(report.get("contenders", [])) == 1
            and report["contenders"][0]["source"] == contender)
    return report if same else None
