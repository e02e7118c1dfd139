"""A training run's folder, read and written without torch: its file names, ``model.yaml`` and ``metrics.jsonl``.

:mod:`aehrl_core.train.checkpoint` holds the weights (and re-exports these); what needs only a run's description
(validating a sweep file, a sweep's learning curves, resuming a cell) reads it from here.
"""

from __future__ import annotations

import json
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
