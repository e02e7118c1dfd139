"""A training run's folder, read and written without torch: its file names, ``model.yaml`` and ``metrics.jsonl``,
and the run as ``aehrl train`` carries it (:class:`RunMeta`, what ``model.yaml`` says; :class:`RunState`, its
progress).

:mod:`aehrl_core.train.checkpoint` holds the weights (and re-exports these); what needs only a run's description
(validating a sweep file, a sweep's learning curves, resuming a cell) reads it from here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from aehrl_core.errors import CheckpointError
from aehrl_core.files import atomic_write

FORMAT = "aehrl-checkpoint/1"
WEIGHTS, META, STATE = "model.pt", "model.yaml", "checkpoint.pt"
HISTORY = "metrics.jsonl"  #: a row of metrics per iteration


def save_meta(meta: dict[str, Any], path: Path) -> None:
    def write(tmp):
        Path(tmp).write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")

    atomic_write(path, write)


def load_meta(directory: Path) -> dict[str, Any]:
    path = Path(directory) / META
    if not path.is_file():
        raise CheckpointError(f"{directory}: not a checkpoint directory (no {META})")
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise CheckpointError(f"{path}{where}: invalid YAML ({problem})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{path}: unreadable ({getattr(exc, 'strerror', None) or 'not UTF-8 text'})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not an {FORMAT} file (its format: key is missing or different)")
    missing = [key for key in ("model", "hierarchy", "scenario") if key not in meta]
    if missing:
        raise CheckpointError(f"{path}: incomplete, no {', '.join(missing)}")
    return meta


def load_history(directory: Path) -> list[dict[str, Any]]:
    """A run's metrics, one row per iteration done (its ``metrics.jsonl``)."""
    path = Path(directory) / HISTORY
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{directory}: no readable {HISTORY} "
                              f"({getattr(exc, 'strerror', None) or 'not UTF-8 text'})") from None
    rows = []
    for number, line in enumerate(lines, 1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as exc:
            raise CheckpointError(f"{path}:{number}: not a JSON line ({exc.msg})") from None
    return rows


@dataclass
class RunMeta:
    """What a run's ``model.yaml`` says of it besides its best iteration: the model, what it trains on, and where it
    is tracked (:meth:`document` adds the iteration, its validation scores and the time)."""

    model: str
    setting: str
    seed: int
    hierarchy: dict[str, Any]  #: the resolved hierarchy
    trainer: dict[str, Any]  #: the trainer's type and config
    scenario: dict[str, Any]  #: the scenario's config
    versions: dict[str, str]
    init: str | None = None  #: the run whose best weights it started from (a fine-tune)
    tracking: dict[str, str] | None = None  #: its MLflow store, run and experiment

    def document(self, iteration: int, validation: dict[str, float] | None, created: str) -> dict[str, Any]:
        """The ``model.yaml`` of the run at ``iteration``, whose validation scores were ``validation``."""
        extra = {key: value for key, value in (("init", self.init), ("tracking", self.tracking)) if value is not None}
        return {"format": FORMAT, "model": self.model, "setting": self.setting, "seed": self.seed,
                "hierarchy": self.hierarchy, "trainer": self.trainer, "scenario": self.scenario,
                "versions": self.versions, **extra, "iteration": iteration, "validation": validation,
                "created": created}


@dataclass
class RunState:
    """A run's progress, kept in ``checkpoint.pt`` beside the trainer's state (as JSON: :meth:`to_json`): a row of
    metrics per iteration done, the best validation so far, its MLflow run, and whether it finished (every
    iteration, its artifacts, its MLflow run ended FINISHED)."""

    history: list[dict[str, float]] = field(default_factory=list)
    best: dict[str, float] | None = None  #: the best validation: its ``iteration`` and ``val/*`` scores
    run_id: str | None = None
    finished: bool = False

    @property
    def iterations(self) -> int:
        """Iterations done: one history row each."""
        return len(self.history)

    def to_json(self) -> str:
        return json.dumps({"history": self.history, "best": self.best, "run_id": self.run_id,
                           "finished": self.finished})

    @classmethod
    def from_json(cls, text: str) -> RunState:
        saved = json.loads(text)
        return cls(saved.get("history", []), saved.get("best"), saved.get("run_id"), bool(saved.get("finished")))
