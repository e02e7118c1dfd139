"""A trained model logged to MLflow (``runs:/<id>/model``, :mod:`aehrl_core.train.pyfunc`), fetched back as a
checkpoint folder for :func:`aehrl_core.load_policy`."""

from __future__ import annotations

import os
from pathlib import Path

import mlflow
from mlflow.exceptions import MlflowException

from aehrl_core.errors import ArgumentError
from aehrl_core.tracking import check_reachable, resolve_uri
from aehrl_core.train.run_folder import META

_BAR = "MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR"


def download(uri: str, dst: Path, tracking_uri: str | None = None) -> Path:
    """The checkpoint folder of a logged model (``runs:/<id>/model``, ``models:/...``), downloaded into ``dst``.

    A run from before the pyfunc model holds ``model/model.pt`` and ``model/model.yaml`` directly: found too.
    """
    tracking_uri = resolve_uri(tracking_uri)
    check_reachable(tracking_uri)
    bar = os.environ.get(_BAR)
    os.environ[_BAR] = "false"  # stderr keeps to one line on an error; the bar is back after
    try:
        local = Path(mlflow.artifacts.download_artifacts(artifact_uri=uri, dst_path=str(dst),
                                                         tracking_uri=tracking_uri))
    except MlflowException as exc:
        raise ArgumentError(f"{uri}: {str(exc).splitlines()[0]} (tracking URI {tracking_uri})") from None
    finally:
        if bar is None:
            del os.environ[_BAR]
        else:
            os.environ[_BAR] = bar
    folder = local / "artifacts" if (local / "artifacts" / META).is_file() else local
    if not (folder / META).is_file():
        raise ArgumentError(f"{uri}: not an aehrl model (no {META} in it)")
    return folder
