"""Self-describing checkpoints: weights-only ``.pt`` files beside a plain ``model.yaml``.

``OUT/model.pt``      best-on-validation weights (a state dict: tensors only)
``OUT/model.yaml``    the resolved hierarchy and scenario, seed, iteration, scores, versions, run id
``OUT/checkpoint.pt`` the last state for ``--resume``: weights, optimiser, RNG states, iteration

Everything is loaded with ``torch.load(..., weights_only=True)``: a file carrying code (a pickle
payload) is refused, never executed. Writes are atomic (temporary file, then rename) and
honour the umask.
"""

from __future__ import annotations

import pickle
import platform
import re
from pathlib import Path
from typing import Any, NamedTuple

import numpy
import torch

from aehrl_core.errors import CheckpointError
from aehrl_core.files import atomic_write
from aehrl_core.train.run_folder import (  # noqa: F401 -- re-exported: a run folder's files, as ck.META etc.
    FORMAT, HISTORY, META, STATE, WEIGHTS, RunState, load_history, load_meta, save_meta)
from aehrl_core.version import __version__


def save_tensors(obj: Any, path: Path) -> None:
    atomic_write(path, lambda tmp: torch.save(obj, tmp))


def load_tensors(path: Path, *, map_location: str | torch.device = "cpu") -> Any:
    """``torch.load(weights_only=True)``; anything but plain tensors and containers is refused."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    try:
        return torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as exc:  # torch's text advises weights_only=False: exactly what must not happen
        found = re.search(r"GLOBAL ([\w.]+)", str(exc))
        what = f" (it needs {found.group(1)})" if found else ""
        raise CheckpointError(f"{path}: not a plain weights file: it holds Python objects besides tensors{what}; "
                              "refused to load it, since unpickling them could run code") from None
    except Exception:  # noqa: BLE001 -- EOFError, KeyError, zip RuntimeErrors: all say "not torch.save output"
        raise CheckpointError(f"{path}: not a readable weights file (empty, truncated or not written by "
                              "torch.save)") from None


class Saved(NamedTuple):
    """What ``checkpoint.pt`` holds: the trainer's state (weights, optimiser, RNGs, iteration) and the run's."""

    trainer: dict[str, Any]
    run: RunState


def save_state(saved: Saved, path: Path) -> None:
    """Write ``checkpoint.pt``: the trainer's tensors, and the run's state as JSON beside them."""
    save_tensors({"trainer": saved.trainer, "run": saved.run.to_json()}, path)


def load_state(path: Path, *, map_location: str | torch.device = "cpu") -> Saved:
    """Read ``checkpoint.pt`` (:func:`load_tensors`: plain tensors only)."""
    saved = load_tensors(path, map_location=map_location)
    return Saved(saved["trainer"], RunState.from_json(saved["run"]))


def check_fits(weights: Any, expected: dict[str, torch.Tensor], path: Path, model: str) -> None:
    """Refuse ``weights`` that do not fit ``expected`` (a module's state dict), naming the first tensor that differs."""
    if not isinstance(weights, dict) or not all(isinstance(v, torch.Tensor) for v in weights.values()):
        raise CheckpointError(f"{path}: not a state dict (names to tensors)")
    missing = [k for k in expected if k not in weights]
    extra = [k for k in weights if k not in expected]
    if missing or extra:
        told = []
        if missing:
            told.append(f"{len(missing)} tensor(s) of {model} missing, e.g. '{missing[0]}'")
        if extra:
            told.append(f"{len(extra)} unknown tensor(s), e.g. '{extra[0]}'")
        raise CheckpointError(f"{path}: weights do not fit {model}: {'; '.join(told)}")
    for key, tensor in expected.items():
        if tuple(weights[key].shape) != tuple(tensor.shape):
            raise CheckpointError(f"{path}: tensor '{key}' has shape {tuple(weights[key].shape)}, {model} needs "
                                  f"{tuple(tensor.shape)} (trained with another hierarchy or scenario?)")


def load_weights(module: torch.nn.Module, directory: Path, model: str, *,
                 map_location: str | torch.device = "cpu") -> None:
    """Load the best weights of the run in ``directory`` (its ``model.pt``) into ``module`` (the network of
    ``model``), refusing weights that do not fit it (:func:`check_fits`)."""
    path = Path(directory) / WEIGHTS
    weights = load_tensors(path, map_location=map_location)
    check_fits(weights, module.state_dict(), path, model)
    module.load_state_dict(weights)


def versions() -> dict[str, str]:
    return {"aehrl": __version__, "torch": str(torch.__version__), "numpy": numpy.__version__,
            "python": platform.python_version()}
