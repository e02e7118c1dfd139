"""Shared fixtures: the installed plugins, the settings, the worked examples."""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from helpers import EXAMPLES, GATE_PLUGIN, with_gate_plugin


def pytest_collection_modifyitems(items) -> None:
    """The longest files first, by the sum of their tests' ``slow(seconds=N)``: xdist (``--dist loadfile``)
    hands files to its workers in this order, so the long ones start at once and the short ones fill in
    at the end (in collection order they came last, and one worker waited for the other)."""
    cost: dict = {}
    for item in items:
        for mark in item.iter_markers("slow"):
            cost[item.path] = cost.get(item.path, 0) + mark.kwargs.get("seconds", 10)
    items.sort(key=lambda item: -cost.get(item.path, 0))  # stable: a file's tests stay together, in order


@pytest.fixture(scope="session")
def setting_a():
    import aehrl_core as ae

    return ae.load_scenario("setting_a")


@pytest.fixture(scope="session")
def examples() -> dict[str, dict]:
    return {e["stem"]: e for e in json.loads((EXAMPLES / "expected.json").read_text())}


@pytest.fixture(scope="module")
def one_torch_thread():
    """torch on one intra-op thread for a module: small networks and tiny batches on a shared two-core
    machine, where two threads spend more time waiting for each other than computing."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="session")
def _migrated_store(tmp_path_factory) -> Path:
    """An empty MLflow SQLite store, its schema made once a run: MLflow's alembic migrations of a fresh
    database take 5-20 s on the 2-core machine, a copy of the file a few milliseconds. Under xdist the
    workers share it through their common temporary root (whoever finishes first renames it into place;
    two workers racing both migrate, as each did before)."""
    from mlflow.tracking import MlflowClient

    root = tmp_path_factory.getbasetemp()
    shared = (root.parent if "PYTEST_XDIST_WORKER" in os.environ else root) / "migrated-mlflow.db"
    if not shared.is_file():
        path = tmp_path_factory.mktemp("migrated-store") / "mlflow.db"
        MlflowClient(f"sqlite:///{path}").search_experiments()
        os.replace(path, shared)  # atomic: a worker copying it sees the old whole file or the new one
    return shared


@pytest.fixture
def mlflow_store(_migrated_store, tmp_path) -> Callable[..., str]:
    """``mlflow_store(folder=tmp_path)``: a fresh copy of the migrated store as ``folder/mlflow.db``, its URI."""

    def make(folder: Path = tmp_path) -> str:
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copy(_migrated_store, folder / "mlflow.db")
        return f"sqlite:///{folder / 'mlflow.db'}"

    return make


@pytest.fixture
def gated_trainer(monkeypatch):
    """The ``gated`` test trainer registered in this process as well (tests/data/plugins/gate on sys.path)."""
    from aehrl_core.plugins import default_plugins

    monkeypatch.syspath_prepend(str(GATE_PLUGIN))
    default_plugins.cache_clear()
    yield
    default_plugins.cache_clear()  # the next caller builds the plugins again, without it


@pytest.fixture(scope="module")
def local_ray():
    """Ray in this process for a module's sweeps, on one CPU (one worker process, which imports torch once):
    the suite's other worker has the machine's other core. The gated test trainer is on its workers' path."""
    import ray

    previous = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = with_gate_plugin()  # Ray's workers inherit it: the gated trainer is theirs too
    try:
        ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    finally:
        if previous is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = previous
    yield ray
    ray.shutdown()
