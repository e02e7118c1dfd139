"""The trained model in MLflow is a pyfunc model: ``mlflow.pyfunc.load_model("runs:/<id>/model")`` plans,
and ``aehrl_core.load_policy`` takes the same URI."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import aehrl_core as ae
from aehrl_core.errors import ArgumentError
from helpers import EXAMPLES, TINY, assert_one_line_error, run_cli

CONTEXTS = [EXAMPLES / "03-setting-a-random-plan.context.json", EXAMPLES / "02-queue-for-one-operator.context.json"]


@pytest.fixture(scope="module")
def logged(tmp_path_factory, _migrated_store, one_torch_thread):
    """``(tracking URI, train result)``: one 1-iteration training run in a SQLite store, artifacts beside it."""
    from mlflow.tracking import MlflowClient

    folder = tmp_path_factory.mktemp("pyfunc")
    shutil.copy(_migrated_store, folder / "mlflow.db")
    uri = f"sqlite:///{folder / 'mlflow.db'}"
    MlflowClient(uri).create_experiment("aehrl", artifact_location=str(folder / "artifacts"))  # not ./mlruns
    result = ae.train_model("hrl2", "setting_a", iterations=1, out=folder / "run", tracking_uri=uri,
                            progress=False, overrides=TINY)
    return uri, result


def _contexts() -> list[dict]:
    return [json.loads(path.read_text()) for path in CONTEXTS]


def test_mlflow_loads_the_trained_model_as_pyfunc_and_it_plans_as_the_checkpoint(logged, monkeypatch):
    import mlflow
    from mlflow.tracking import MlflowClient

    uri, result = logged
    files = {f.path for f in MlflowClient(uri).list_artifacts(result.run_id, "model")}
    assert {"model/MLmodel", "model/artifacts"} <= files and not any(f.endswith(".pkl") for f in files)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    model = mlflow.pyfunc.load_model(f"runs:/{result.run_id}/model")
    local = ae.load_policy(result.out)
    expected = [local.assign(c).model_dump(mode="json") for c in _contexts()]
    assert len(expected) == 2 and len(expected[1]["assignments"]) != len(expected[0]["assignments"])
    assert model.predict(_contexts()) == expected  # a list of contexts, of two team sizes
    assert model.predict(json.dumps(_contexts()[0])) == expected[:1]  # one context as JSON text
    assert model.predict(_contexts()[1]) == expected[1:]


def test_load_policy_takes_a_runs_uri(logged, monkeypatch):
    uri, result = logged
    local = ae.load_policy(result.out)
    remote = ae.load_policy(f"runs:/{result.run_id}/model", tracking_uri=uri)
    assert remote.name == local.name == "HRL2" and remote.meta == local.meta
    assert remote.assign(CONTEXTS[0]) == local.assign(CONTEXTS[0])
    assert (remote.source, local.source) == (f"runs:/{result.run_id}/model", str(result.out))  # not a deleted download
    assert ae.load_policy(Path(result.out) / "model.pt").source == str(result.out)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    assert ae.load_policy(f"runs:/{result.run_id}/model").assign(CONTEXTS[0]) == local.assign(CONTEXTS[0])


def test_a_bad_run_id_is_one_line(logged, monkeypatch):
    uri, result = logged
    with pytest.raises(ArgumentError, match=r"^runs:/0123456789abcdef/model: .*0123456789abcdef"):
        ae.load_policy("runs:/0123456789abcdef/model", tracking_uri=uri)
    with pytest.raises(ArgumentError, match=f"runs:/{result.run_id}/nothing"):
        ae.load_policy(f"runs:/{result.run_id}/nothing", tracking_uri=uri)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    assert_one_line_error(run_cli("assign", "runs:/0123456789abcdef/model", CONTEXTS[0]),
                         "runs:/0123456789abcdef/model")


def test_aehrl_assign_takes_a_runs_uri_and_its_store(logged, tmp_path):
    uri, result = logged
    out = tmp_path / "plan.json"
    assert run_cli("assign", f"runs:/{result.run_id}/model", str(CONTEXTS[0]), "--tracking-uri", uri,
                   "--out", str(out)).returncode == 0
    assert ae.load_plan(out, ae.load_context(CONTEXTS[0]))[0] == ae.load_policy(result.out).assign(CONTEXTS[0])
