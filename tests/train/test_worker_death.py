"""``aehrl train``'s simulator workers end with it, even when it is killed with SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from helpers import AEHRL

SETTINGS = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 8, "epochs": 1, "validation_contexts": 4,
            "validate_every": 1000, "workers": 2, "threads": 1}


def _children(pid: int) -> dict[int, str]:
    """Live (not zombie) children of ``pid``: their command lines, from /proc."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # it ended while we looked
            continue
        state, ppid = stat.rsplit(")", 1)[1].split()[:2]
        if int(ppid) == pid and state != "Z":
            found[int(entry.name)] = cmdline
    return found


def _alive(pids) -> list[int]:
    out = []
    for pid in pids:
        try:
            if Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
                out.append(pid)
        except OSError:
            pass
    return out


def _wait_for(predicate, timeout: float, interval: float = 0.1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    return predicate()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; PR_SET_PDEATHSIG is Linux's")
def test_sigkilled_train_takes_its_workers_with_it(tmp_path):
    overrides = [a for k, v in SETTINGS.items() for a in ("--set", f"{k}={v}")]
    train = subprocess.Popen([*AEHRL, "train", "aehrl4", "--iterations", "100000", "--no-tracking", "--quiet",
                              "--out", str(tmp_path / "run"), *overrides], cwd=tmp_path,
                             env={**os.environ, "MPLBACKEND": "Agg"}, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    everything: set[int] = set()
    try:
        def workers():
            found = {p: c for p, c in _children(train.pid).items() if "multiprocessing.spawn" in c}
            if train.poll() is not None:
                pytest.fail(f"train ended before its workers started: {train.communicate()}")
            return found if len(found) == 2 else None

        started = _wait_for(workers, timeout=180)
        assert started, "no two simulator workers within 180 s"
        everything = set(_children(train.pid))  # the workers and multiprocessing's resource tracker
        train.send_signal(signal.SIGKILL)
        train.communicate(timeout=30)
        assert _wait_for(lambda: not _alive(everything), timeout=10), \
            {p: Path(f"/proc/{p}/cmdline").read_bytes()[:120] for p in _alive(everything)}
    finally:
        if train.poll() is None:
            train.kill()
            train.communicate()
        for pid in _alive(everything):  # never leave a worker behind, even when the test fails
            os.kill(pid, signal.SIGKILL)
