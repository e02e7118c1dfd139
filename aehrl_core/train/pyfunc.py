"""The trained policy as an MLflow pyfunc model: ``mlflow.pyfunc.load_model("runs:/<id>/model")``.

Logged from code (MLflow's "models from code"): this file is the model's code, copied beside
``artifacts/model.pt`` and ``artifacts/model.yaml``; nothing is pickled. ``predict`` takes one
context (a dict or its JSON text) or a list of them and returns one plan dict per context, greedy.
:func:`aehrl_core.train.download.download` fetches a logged model back as a checkpoint folder.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import mlflow
from mlflow.pyfunc import PythonModel

from aehrl_core.planning.assign import load_policy
from aehrl_core.tracking import Tracker
from aehrl_core.train import checkpoint as ck
from aehrl_core.version import __version__

ARTIFACT_PATH = "model"  #: where the model sits among a training run's artifacts


class PolicyModel(PythonModel):
    """A checkpoint's policy behind MLflow's ``predict``: contexts in, plans out."""

    # predict takes dicts or JSON text, which no MLflow type hint covers: without this switch of MLflow's
    # (its ChatModel's), every import warns that predict has no type hints
    _skip_type_hint_validation = True

    def load_context(self, context) -> None:
        self.policy = load_policy(Path(context.artifacts[ck.WEIGHTS]).parent)

    def predict(self, context, model_input, params=None):  # noqa: ARG002 -- MLflow's signature
        """One context (dict or JSON text) -> ``[plan]``; a list of them -> one plan each (plans as dicts)."""
        if isinstance(model_input, str):
            model_input = json.loads(model_input)
        contexts = [model_input] if isinstance(model_input, dict) else list(model_input)
        return [self.policy.assign(json.loads(c) if isinstance(c, str) else c).model_dump(mode="json")
                for c in contexts]  # one at a time: a batch must share its team size


def log_model(tracker: Tracker, checkpoint: Path) -> None:
    """Save ``checkpoint``'s ``model.pt`` and ``model.yaml`` as a pyfunc model, logged as the tracker's run's
    ``model/``."""
    with tempfile.TemporaryDirectory() as tmp:
        mlflow.pyfunc.save_model(Path(tmp) / ARTIFACT_PATH, python_model=__file__,
                                 artifacts={name: str(checkpoint / name) for name in (ck.WEIGHTS, ck.META)},
                                 pip_requirements=[f"aehrl=={__version__}"])  # not inferred: that loads it twice
        tracker.log_artifacts(Path(tmp) / ARTIFACT_PATH, ARTIFACT_PATH)


if __name__ != "aehrl_core.train.pyfunc":  # run by MLflow as the model's code, not imported
    mlflow.models.set_model(PolicyModel())
