"""Several processes write one SQLite store at once (MLflow's busy timeout waits out the locks) and
batches over MLflow's limits (100 params, 1000 metrics per request) are split by MLflow's client."""

from __future__ import annotations

import subprocess
import sys

import pytest

#: a writer: its own run; 150 params, 25 single-step writes (many small transactions), 1500 metrics at once
WRITER = """
import sys
from aehrl_core.tracking import Tracker
uri, name = sys.argv[1], sys.argv[2]
tracker = Tracker(uri)
tracker.start(name, {"aehrl.kind": "test"})
tracker.log_params({f"p{i}": i for i in range(150)})
for step in range(25):
    tracker.log_metrics([(step, {"a": step})])
    tracker.set_tags({"last": str(step)})
tracker.log_metrics([(step, {"b": step}) for step in range(1500)])
tracker.end()
"""


@pytest.mark.slow(seconds=15)
def test_concurrent_writers_to_one_sqlite_store_lose_nothing(mlflow_store):
    from mlflow.tracking import MlflowClient

    uri = mlflow_store()
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, uri, f"w{n}"], stderr=subprocess.PIPE, text=True)
               for n in range(4)]
    errors = [w.communicate(timeout=300)[1] for w in writers]
    assert [w.returncode for w in writers] == [0] * 4, errors

    client = MlflowClient(tracking_uri=uri)
    experiment = client.get_experiment_by_name("aehrl")  # created by one writer, found by the others
    runs = client.search_runs([experiment.experiment_id])
    assert sorted(r.info.run_name for r in runs) == ["w0", "w1", "w2", "w3"]
    for run in runs:
        assert run.info.status == "FINISHED"
        assert run.data.params == {f"p{i}": str(i) for i in range(150)} and run.data.tags["last"] == "24"
        assert sorted(m.step for m in client.get_metric_history(run.info.run_id, "a")) == list(range(25))
        assert sorted(m.step for m in client.get_metric_history(run.info.run_id, "b")) == list(range(1500))


def test_an_sqlite_store_keeps_its_artifacts_beside_it_whatever_folder_a_command_runs_from(tmp_path, monkeypatch,
                                                                                            mlflow_store):
    from aehrl_core.tracking import Tracker

    uri = mlflow_store(tmp_path / "store")
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")  # MLflow's default would be this folder's mlruns/
    tracker = Tracker(uri)
    tracker.start("r", {"aehrl.kind": "test"})
    note = tmp_path / "note.txt"
    note.write_text("kept")
    tracker.log_artifact(note)
    tracker.end()
    (kept,) = (tmp_path / "store" / "mlruns" / "aehrl").glob("*/artifacts/note.txt")
    assert kept.read_text() == "kept" and not (tmp_path / "elsewhere" / "mlruns").exists()
