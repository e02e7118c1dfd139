"""Self-describing checkpoints: weights-only ``.pt`` files beside a plain ``model.yaml``.

``OUT/model.pt``      best-on-validation weights (a state dict: tensors only)
``OUT/model.yaml``    the resolved hierarchy and scenario, seed, iteration, scores, versions, run id
``OUT/checkpoint.pt`` the last state for ``--resume``: weights, optimiser, RNG states, iteration

Everything is loaded with ``torch.load(..., weights_only=True)``: a file carrying code (a pickle
payload) is refused, never executed. Writes are atomic (temporary file, then rename).
"""

from __future__ import annotations

import os
import platform
import tempfile
from pathlib import Path
from typing import Any

import torch
import yaml

from aehrl_core.errors import CheckpointError

FORMAT = "aehrl-checkpoint/1"
WEIGHTS, META, STATE = "model.pt", "model.yaml", "checkpoint.pt"


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_tensors(obj: Any, path: Path) -> None:
    _atomic(Path(path), lambda tmp: torch.save(obj, tmp))


def save_meta(meta: dict[str, Any], path: Path) -> None:
    def write(tmp):
        Path(tmp).write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")

    _atomic(Path(path), write)


def load_tensors(path: Path, *, map_location: str | torch.device = "cpu") -> Any:
    """``torch.load(weights_only=True)``; anything but plain tensors and containers is refused."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    try:
        return torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # noqa: BLE001 -- pickle.UnpicklingError, RuntimeError, EOFError, zip errors
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(f"{path}: not a plain weights file, refused to load it ({first[:160]})") from None


def load_meta(directory: Path) -> dict[str, Any]:
    path = Path(directory) / META
    if not path.is_file():
        raise CheckpointError(f"{directory}: not a checkpoint directory (no {META})")
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise CheckpointError(f"{path}: unreadable ({str(exc).splitlines()[0]})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not an {FORMAT} file")
    return meta


def versions() -> dict[str, str]:
    import numpy

    from aehrl_core import __version__

    return {"aehrl": __version__, "torch": str(torch.__version__), "numpy": numpy.__version__,
            "python": platform.python_version()}
