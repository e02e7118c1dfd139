"""Helpers shared by the tests (importable as ``helpers`` thanks to ``pythonpath = tests``)."""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: copy of ../shared/examples (worked missions with their exact results), so a clean clone has them
EXAMPLES = ROOT / "tests" / "data" / "examples"
AEHRL = [sys.executable, "-m", "aehrl_core.cli"]
#: the ``gated`` test trainer (PPO that stops at ``gate_at`` until ``$AEHRL_TEST_GATE/open`` exists)
GATE_PLUGIN = ROOT / "tests" / "data" / "plugins" / "gate"
#: the smallest trainer a test trains with: 2 contexts x 2 samples, one epoch, validation every iteration,
#: PPO alone (the bundled hierarchies' warm start is tested in tests/train/test_imitation.py and the demo test)
TINY = {"batch_contexts": 2, "samples_per_context": 2, "minibatch": 4, "epochs": 1, "validation_contexts": 2,
        "validate_every": 1, "workers": 0, "threads": 1, "imitation.iterations": 0}


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``aehrl ARGS`` in this process, output captured: what ``python -m aehrl_core.cli`` runs
    (:func:`aehrl_core.cli.main`), without paying Python's start and torch's import again. An exception
    that escapes ``main`` (a real process would print its traceback) fails the test with it."""
    from aehrl_core.cli import main

    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:  # argparse's errors, --help, --version
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def run_process(*args: str, cwd: Path | None = None, env: dict | None = None) -> subprocess.CompletedProcess:
    """``aehrl ARGS`` in a subprocess, text output captured: for what only a process of its own shows (its
    plugins found afresh, its environment, its exit status and umask)."""
    full_env = {**os.environ, "MPLBACKEND": "Agg", **(env or {})}
    return subprocess.run([*AEHRL, *[str(a) for a in args]], capture_output=True, text=True, cwd=cwd,
                          env=full_env, timeout=600)


def assert_one_line_error(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    """Exit 2, no traceback, exactly one line on stderr containing every fragment."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


def with_gate_plugin() -> str:
    """``PYTHONPATH`` with the gated test trainer (tests/data/plugins/gate) on it."""
    return os.pathsep.join(filter(None, [str(GATE_PLUGIN), os.environ.get("PYTHONPATH")]))


def sweep_runs(uri: str, sweep_name: str | None, kind: str) -> list:
    """The runs of one kind in the store, of one sweep (tagged), or all of them (``sweep_name=None``)."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    experiment = client.get_experiment_by_name("aehrl")
    if experiment is None:  # nothing was ever logged to this store
        return []
    which = f"tags.`aehrl.sweep` = '{sweep_name}' and " if sweep_name else ""
    return client.search_runs([experiment.experiment_id], which + f"tags.`aehrl.kind` = '{kind}'")


def metric_steps(uri: str, run_id: str, key: str = "train/score_mean") -> list[int]:
    """The steps at which ``run_id`` logged ``key``, sorted (a lost or doubled one shows)."""
    from mlflow.tracking import MlflowClient

    return sorted(m.step for m in MlflowClient(uri).get_metric_history(run_id, key))


#: WP1 (hierarchies/wp1.yaml) at a width tests afford: the greedy plan as its reference, one option, nar
WP_SMALL = {"name": "WP1-small", "reference": "greedy", "embedding": {"type": "linear", "d": 16},
            "options": [{"name": "plan", "fields": ["robot", "nav", "capture", "detect"],
                         "encoder": {"type": "hca", "heads": 2, "layers": 2}, "policy": {"type": "nar"}}]}


def validate_reports_each(folder: str, cases: dict, good: str) -> subprocess.CompletedProcess:
    """``aehrl validate`` on every broken file of ``cases`` (name -> (line, column, key, fragments)) under
    ``folder`` and on the good file ``good``, in one process: each broken file is its own line on stderr, at its
    ``file:line:col key``, and the command still checks the others. Returns the run."""
    names = sorted(cases)
    proc = run_cli("validate", *[f"{folder}/{n}" for n in names], good, cwd=ROOT)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == len(names)
    for name, got in zip(names, lines):
        line, column, key, fragments = cases[name]
        assert got.startswith(f"aehrl validate: {folder}/{name}:{line}:{column} {key}: "), got
        assert all(f in got for f in fragments), got
    return proc


class CtrlCInItsFinaliser:
    """Ctrl-C while this object's finaliser runs: Python prints the KeyboardInterrupt raised there and drops it
    (make one and let it go: it is collected at once)."""

    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs between these steps, inside the finaliser
            pass
