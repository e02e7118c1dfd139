"""``make demo`` end to end on toy budgets (``--scale 0.01``, 2 evaluation contexts), and its resume."""

from __future__ import annotations

import json
import os
import subprocess
import sys


def _demo(cwd) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("MLFLOW_TRACKING_URI", None)  # the embedded default: sqlite:///mlflow.db in cwd
    return subprocess.run([sys.executable, "-m", "aehrl_core.demo", "--scale", "0.01", "--episodes", "2", "--quiet"],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_demo_runs_to_the_end_and_a_rerun_resumes_instead_of_retraining(tmp_path):
    first = _demo(tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    for row in ("| AeHRL4 |", "| AtHRL4 |", "| HRL4 |", "| AtRL |", "| RA |", "| greedy |", "| local_search@8000 |"):
        assert row in first.stdout, row
    assert "demo finished in" in first.stdout
    out = tmp_path / "demo"
    for picture in ("aehrl4-timeline.png", "aehrl4-map.png", "aehrl4-attention.png"):
        assert (out / "pictures" / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((out / "evaluation-setting_a.json").read_text())
    assert report["episodes"] == 2 and len(report["contenders"]) == 7
    assert (tmp_path / "mlflow.db").is_file()

    second = _demo(tmp_path)
    assert second.returncode == 0, second.stderr[-2000:]
    assert second.stdout.count("already trained") == 4
