"""The one place that talks to MLflow.

Default store: ``sqlite:///mlflow.db`` in the working directory (MLflow's file store is refused).
Any database or ``http(s)://`` server URI works. Several processes can share one SQLite store:
MLflow opens every SQLite connection with ``PRAGMA busy_timeout = 20000``, so a writer waits up to 20 s for
another's lock (mlflow/store/db/utils.py), and ``MlflowClient.log_batch`` splits batches over
MLflow's limits (100 params or tags, 1000 metrics per request) itself. Experiments are tagged for MLflow's model-training
view and every run with its source (entry point, git commit): the tag names are below.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from aehrl_core.errors import AehrlError

DEFAULT_URI = "sqlite:///mlflow.db"
EXPERIMENT = "aehrl"
_SCHEMES = ("sqlite:", "postgresql", "mysql", "mssql", "http:", "https:", "databricks")
_NOT_DATABASES = ("http:", "https:", "databricks")  #: stores that are not a database URL

# Tag names and values, in one place. MLflow's UI opens an experiment on its GenAI (traces) page
# unless the experiment says it is for model training; the source tags fill the runs table's Source
# column and link a run to the commit of the code that produced it.
TAG_EXPERIMENT_KIND = "mlflow.experimentKind"
EXPERIMENT_KIND = "custom_model_development"
TAG_SOURCE_NAME = "mlflow.source.name"
TAG_SOURCE_TYPE = "mlflow.source.type"
TAG_GIT_COMMIT = "mlflow.source.git.commit"
SOURCE_TYPE = "LOCAL"
TAG_PARENT = "mlflow.parentRunId"  #: never set by aehrl: a child run is collapsed in the UI's table and charts
# aehrl's own tags: what a run is (TAG_KIND: "train" or "evaluation"), of which model, setting and seed;
# an evaluation run's contender, its episodes and evaluation seed, and the training run it evaluates
TAG_KIND, TAG_MODEL, TAG_SETTING, TAG_SEED = "aehrl.kind", "aehrl.model", "aehrl.setting", "aehrl.seed"
TAG_OUT = "aehrl.out"  #: a training run's output folder
TAG_EVAL_SEED, TAG_EPISODES, TAG_CONTENDER = "aehrl.eval_seed", "aehrl.episodes", "aehrl.contender"
TAG_EVALUATION_ID = "aehrl.evaluation_id"  #: one evaluation's runs (its report's ``evaluation_id``)
TAG_TRAIN_RUN_ID, TAG_TRAIN_SETTING = "aehrl.train_run_id", "aehrl.train_setting"
TAG_SWEEP, TAG_CELL = "aehrl.sweep", "aehrl.cell"  #: a sweep cell's runs
PACKAGE_DIR = Path(__file__).resolve().parent

# MLflow's telemetry fetches its config over the network from a background thread at import, and
# on failure pops an environment variable while other threads may be iterating os.environ (an HTTP
# request reading proxy settings): sweep cells died with KeyError '_MLFLOW_TELEMETRY_SESSION_ID'.
# This project makes no network calls at run time, so it is off unless the user switches it on.
os.environ.setdefault("MLFLOW_DISABLE_TELEMETRY", "true")


def resolve_uri(uri: str | None) -> str:
    """The tracking URI to use: the argument, ``$MLFLOW_TRACKING_URI``, or the SQLite default.

    Checked without touching the store: a scheme MLflow knows, a database URL SQLAlchemy can parse,
    a SQLite file whose folder exists. A server is checked by :func:`check_reachable`.
    """
    uri = uri or os.environ.get("MLFLOW_TRACKING_URI") or DEFAULT_URI
    scheme = uri.split(":", 1)[0].lower() if ":" in uri else ""
    if not scheme or len(scheme) == 1 or scheme == "file":  # a path, C:\..., file://: MLflow's file store
        raise AehrlError(f"tracking URI '{uri}': use a database (sqlite:///mlflow.db) or an MLflow server "
                         "(http://host:port); MLflow's file store is not supported")
    if not uri.startswith(_SCHEMES):
        raise AehrlError(f"tracking URI '{uri}': unknown scheme '{scheme}' (use sqlite:///FILE, postgresql://, "
                         "mysql://, mssql://, http(s)://HOST:PORT or databricks)")
    if not uri.startswith(_NOT_DATABASES):
        from sqlalchemy.engine import make_url  # defers sqlalchemy (MLflow's, 0.2 s): only a database URI needs it
        from sqlalchemy.exc import ArgumentError  # defers sqlalchemy

        try:
            url = make_url(uri)
        except ArgumentError:
            raise AehrlError(f"tracking URI '{uri}': not a database URL (SQLite is sqlite:///relative/path.db "
                             "or sqlite:////absolute/path.db)") from None
        file = _sqlite_file(url)
        if file is not None and not file.parent.is_dir():
            raise AehrlError(f"tracking URI '{uri}': folder {file.parent} does not exist")
    return uri


def _sqlite_file(url) -> Path | None:
    """The database file of a SQLAlchemy URL, absolute; None for another database or one in memory."""
    if url.get_backend_name() != "sqlite" or url.database in (None, "", ":memory:"):
        return None
    return Path(url.database).expanduser().resolve()


def check_reachable(uri: str, timeout: float = 5.0) -> None:
    """For an ``http(s)://`` URI, fail within ``timeout`` seconds unless its server accepts a connection.

    MLflow's client retries an unreachable server for minutes, silently; this is asked once, up front.
    """
    if not uri.startswith(("http:", "https:")):
        return
    parts = urlsplit(uri)
    try:
        host, port = parts.hostname, parts.port or (443 if parts.scheme == "https" else 80)
    except ValueError:
        raise AehrlError(f"tracking URI '{uri}': not a valid server address (http://host:port)") from None
    if not host:
        raise AehrlError(f"tracking URI '{uri}': no host (http://host:port)")
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        why = f"no answer within {timeout:g} s" if isinstance(exc, TimeoutError) else \
            (exc.strerror or type(exc).__name__).lower()
        raise AehrlError(f"tracking server {uri} cannot be reached ({why}): start it, or use --no-tracking") from None


def flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """Nested config -> ``{"trainer.lr": "0.0005", ...}`` (MLflow params are flat strings)."""
    out: dict[str, str] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{name}."))
        elif isinstance(value, (list, tuple)) and any(isinstance(v, Mapping) for v in value):
            for n, item in enumerate(value):
                out.update(flatten(item, f"{name}.{n}.") if isinstance(item, Mapping) else {f"{name}.{n}": str(item)})
        else:
            out[name] = json.dumps(value) if isinstance(value, (list, tuple)) else str(value)
    return out


def entry_point(argv: list[str] | None = None) -> str:
    """What started this process, for ``mlflow.source.name``: ``aehrl train``, ``python -m aehrl_core.demo``,
    else the script's file name (``my_study.py``), the package run with ``-m`` (``pytest``) or ``python``
    (``-c``, a notebook)."""
    argv = sys.argv if argv is None else argv
    if not argv or not argv[0] or argv[0] == "-c":
        return "python"
    script = Path(argv[0])
    inside = script.suffix == ".py" and script.resolve().parent.is_relative_to(PACKAGE_DIR)
    if script.name == "aehrl" or inside and script.resolve() in (PACKAGE_DIR / "__main__.py",
                                                                 PACKAGE_DIR / "cli" / "__main__.py"):
        command = next((a for a in argv[1:] if not a.startswith("-")), None)
        return f"aehrl {command}" if command else "aehrl"
    if inside:  # python -m aehrl_core.demo runs aehrl_core/demo/__main__.py
        module = script.resolve().relative_to(PACKAGE_DIR.parent).with_suffix("")
        return "python -m " + ".".join(module.parts[:-1] if module.name == "__main__" else module.parts)
    return script.parent.name if script.name == "__main__.py" else script.name  # python -m pytest: pytest


def git_commit(*folders: str | Path, timeout: float = 2.0) -> str | None:
    """``git rev-parse HEAD`` in the first of ``folders`` inside a git repository; None without one (or git)."""
    for folder in folders:
        try:
            done = subprocess.run(["git", "rev-parse", "HEAD"], cwd=folder, capture_output=True, text=True,
                                  timeout=timeout, check=False)
        except (OSError, subprocess.SubprocessError):  # no git, a folder gone, a hung filesystem
            continue
        commit = done.stdout.strip()
        if done.returncode == 0 and len(commit) >= 40:
            return commit
    return None


def source_tags(argv: list[str] | None = None) -> dict[str, str]:
    """The source tags of a run started now: entry point, ``LOCAL``, and the git commit where there is one.

    The commit is the package's own repository (the code that ran) when aehrl is installed from a
    checkout, else the working directory's (a project that uses an installed aehrl).
    """
    tags = {TAG_SOURCE_NAME: entry_point(argv), TAG_SOURCE_TYPE: SOURCE_TYPE}
    try:
        here = [Path.cwd()]
    except OSError:  # the working directory was removed under us
        here = []
    commit = git_commit(PACKAGE_DIR, *here)
    if commit:
        tags[TAG_GIT_COMMIT] = commit
    return tags


class Tracker:
    """An MLflow run: params, metrics per step, artifacts, and a status that is always ended.

    The experiment is created (or, made by an older aehrl, tagged) as a model-training experiment;
    every run started carries :func:`source_tags`.
    """

    def __init__(self, uri: str | None = None, experiment: str = EXPERIMENT) -> None:
        from mlflow.tracking import MlflowClient

        self.uri = resolve_uri(uri)
        check_reachable(self.uri)
        self.client = MlflowClient(tracking_uri=self.uri)
        exp = self.client.get_experiment_by_name(experiment)
        if exp is None:
            try:
                self.experiment_id = self.client.create_experiment(
                    experiment, artifact_location=artifact_root(self.uri, experiment),
                    tags={TAG_EXPERIMENT_KIND: EXPERIMENT_KIND})
            except Exception:  # noqa: BLE001 -- created concurrently by another process
                self.experiment_id = self.client.get_experiment_by_name(experiment).experiment_id
        else:
            self.experiment_id = exp.experiment_id
            if TAG_EXPERIMENT_KIND not in exp.tags:  # a store from before the tag: the UI opens on traces
                self.client.set_experiment_tag(self.experiment_id, TAG_EXPERIMENT_KIND, EXPERIMENT_KIND)
        self.run_id: str | None = None
        self._source: dict[str, str] | None = None  # asked of git once per tracker, at its first run

    def start(self, run_name: str, tags: Mapping[str, str]) -> str:
        """Create a run with ``tags`` over :func:`source_tags` (the caller's win); returns its id."""
        if self._source is None:
            self._source = source_tags()
        tags = {**self._source, **tags}
        run = self.client.create_run(self.experiment_id, run_name=run_name, tags=tags)
        self.run_id = run.info.run_id
        return self.run_id

    def resume(self, run_id: str) -> None:
        self.run_id = run_id
        self.client.update_run(run_id, status="RUNNING")

    def status(self, run_id: str) -> str | None:
        """A run's MLflow status (``FINISHED``, ``RUNNING``, ``KILLED``, ...); None where the store has no such
        run or it was deleted."""
        try:
            run = self.client.get_run(run_id)
        except Exception:  # noqa: BLE001 -- MlflowException: not in this store
            return None
        return None if run.info.lifecycle_stage == "deleted" else run.info.status

    def log_params(self, params: Mapping[str, Any]) -> None:
        from mlflow.entities import Param

        items = [Param(k, str(v)[:6000]) for k, v in params.items()]
        existing = self.client.get_run(self.run_id).data.params
        self.client.log_batch(self.run_id, params=[p for p in items if p.key not in existing])

    def set_tags(self, tags: Mapping[str, str], run_id: str | None = None) -> None:
        """Tag this run, or the finished run ``run_id`` (a sweep tags a cell's runs once they are done)."""
        from mlflow.entities import RunTag

        self.client.log_batch(run_id or self.run_id, tags=[RunTag(k, str(v)) for k, v in tags.items()])

    def search_runs(self, filter_string: str) -> list:
        """Every run of the experiment that ``filter_string`` (MLflow's search syntax) selects, all pages."""
        runs, token = [], None
        while True:
            page = self.client.search_runs([self.experiment_id], filter_string, max_results=1000, page_token=token)
            runs.extend(page)
            token = page.token
            if not token:
                return runs

    def download_artifact(self, run_id: str, path: str, dst: str | Path) -> Path:
        return Path(self.client.download_artifacts(run_id, path, str(dst)))

    def delete_run(self, run_id: str) -> None:
        self.client.delete_run(run_id)

    def log_metrics(self, rows: Iterable[tuple[int, Mapping[str, float]]]) -> None:
        """Log ``(step, {name: value})`` rows (non-finite values are skipped)."""
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        metrics = [Metric(k, float(v), now, step) for step, values in rows for k, v in values.items()
                   if v is not None and math.isfinite(float(v))]
        self.client.log_batch(self.run_id, metrics=metrics)

    def logged_steps(self, key: str) -> set[int]:
        """The steps at which this run has ``key`` logged already."""
        if self.run_id is None:
            return set()
        return {m.step for m in self.client.get_metric_history(self.run_id, key)}

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.client.log_artifact(self.run_id, str(path), artifact_path)

    def log_artifacts(self, folder: str | Path, artifact_path: str | None = None) -> None:
        """Every file under ``folder``, as ``artifact_path/...``."""
        self.client.log_artifacts(self.run_id, str(folder), artifact_path)

    def end(self, status: str = "FINISHED") -> None:
        if self.run_id is not None:
            self.client.set_terminated(self.run_id, status=status)


def artifact_root(uri: str, experiment: str) -> str | None:
    """Where a new experiment of an SQLite store keeps its artifacts: ``mlruns/EXPERIMENT`` beside the database
    file. MLflow's own default is ``mlruns/`` in the working directory of the process that creates the
    experiment, so a store used from another folder (or a test suite run from the checkout) would leave its
    artifacts there. None, the store's own default, for a server or another database."""
    if uri.startswith(_NOT_DATABASES):
        return None
    from sqlalchemy.engine import make_url  # defers sqlalchemy, as resolve_uri does

    file = _sqlite_file(make_url(uri))
    return None if file is None else str(file.parent / "mlruns" / experiment)


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def start_server(backend_uri: str | None = None, *, host: str = "127.0.0.1", port: int | None = None,
                 artifacts: str | Path | None = None, log: str | Path | None = None, wait_s: float = 120.0):
    """Start ``mlflow server`` (one worker, job execution off) and wait until it answers.

    Returns ``(process, url)``; stop it with :func:`stop_server` (by pid, the whole process group).
    """
    backend = resolve_uri(backend_uri)
    port = port or free_port(host)
    cmd = [sys.executable, "-m", "mlflow", "server", "--backend-store-uri", backend, "--host", host,
           "--port", str(port), "--workers", "1"]
    if artifacts is not None:
        Path(artifacts).mkdir(parents=True, exist_ok=True)
        cmd += ["--artifacts-destination", str(Path(artifacts).resolve()), "--serve-artifacts"]
    env = {**os.environ, "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}
    out = open(log, "ab") if log else subprocess.DEVNULL  # noqa: SIM115 -- owned by the child
    proc = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://{host}:{port}"
    deadline = time.time() + wait_s
    try:
        while time.time() < deadline:
            if proc.poll() is not None:
                raise AehrlError(f"mlflow server exited with status {proc.returncode} (backend {backend})")
            try:
                with urllib.request.urlopen(f"{url}/health", timeout=2) as reply:
                    if reply.status == 200:
                        return proc, url
            except OSError:
                time.sleep(0.5)
        raise AehrlError(f"mlflow server did not answer on {url} within {wait_s:.0f} s")
    except BaseException:  # an error or Ctrl-C while waiting: leave no server behind
        stop_server(proc)
        raise


def stop_server(proc) -> None:
    """Stop a server from :func:`start_server` by its pid (its process group: workers too)."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=20)
        except Exception:  # noqa: BLE001 -- still alive: force it
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
