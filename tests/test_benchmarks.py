"""Every script in benchmarks/ runs to the end on a tiny input: a key a script reads that the code no longer
writes (a metric renamed, an iteration of another kind) fails here, not in a user's hands.

The scripts run in this process (``runpy``, as ``python benchmarks/X.py ARGS`` runs them), on one small
whole-plan run trained once for the module and laid out as one cell of a sweep, so that the sweep reader
has a folder to read too. Nothing here asserts on time.
"""

from __future__ import annotations

import runpy
import sys

import pytest

import aehrl_core as ae
from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.evaluate.runner import evaluate
from helpers import ROOT, TINY, WP_SMALL

BENCHMARKS = ROOT / "benchmarks"
CELL = "wp1-small-setting_a-s0"
#: a trainer as small as a PPO iteration gets, with two warm-start iterations of a cheap teacher first
TINY_TRAINER = ["--set", "batch_contexts=2", "--set", "samples_per_context=2", "--set", "minibatch=4",
                "--set", "epochs=1", "--set", "workers=0", "--set", "threads=1", "--set", "imitation.iterations=2",
                "--set", "imitation.budget=20", "--set", "imitation.steps=1", "--set", "imitation.minibatch=2"]

#: script -> (its arguments, with {run} and {sweep} for the module's run and sweep folder; a line it prints)
CASES = {
    "ablation.py": (["{sweep}", "--reference", "wp1-small"], "| WP1-small | 0 |"),
    "assign.py": (["--run", "{run}", "--settings", "a", "--sizes", "1", "2", "--contexts", "2", "--repeats", "1"],
                  "setting k/i/j"),
    "attention.py": (["{run}", "--episodes", "2", "--uniform"], "greedy plans, every option uniform"),
    "baselines.py": (["--setting", "a", "--contexts", "2", "--budgets", "20", "--runs", "{run}"], "local_search@20"),
    "front.py": (["{run}", "--contexts", "2", "--budgets", "10", "--contenders", "", "+search@10", "--controls", "10"],
                 "| local_search@10 |"),
    "policy.py": (["--batch", "2", "--repeats", "1", "--budget", "1", "--threads", "1", "--settings", "a"],
                  "score+bwd"),
    "simulator.py": (["--contexts", "1", "--plans", "2"], "(b) physics fidelity"),
    "teacher_gap.py": (["{run}", "--contexts", "2", "--budget", "20"], "fields swapped"),
    # the first timed iteration imitates, the second is PPO's: each kind reports the phases it has
    "train.py": (["--settings", "a", "--iterations", "2", *TINY_TRAINER], "setting_a ppo"),
    "whole_plan.py": (["{run}", "--contexts", "2", "--search", "1", "--budget", "20", "--chunk", "2",
                       "--contenders", "", "+passes2"], "WP1-small+passes2"),
}


@pytest.fixture(scope="module")
def sweep(tmp_path_factory, one_torch_thread):
    """A sweep's folder with one training cell (a one-iteration WP1-small, evaluated on two contexts) and one
    baseline cell (greedy), as ``aehrl sweep`` lays them out."""
    root = tmp_path_factory.mktemp("sweep")
    cell = root / "cells" / CELL
    ae.train_model(load_hierarchy(WP_SMALL), "setting_a", iterations=1, seed=0, out=cell / "model", tracking=False,
                   overrides=TINY, progress=False)
    for contender, folder in ((str(cell / "model"), cell), ("greedy", root / "cells" / "greedy")):
        evaluate([contender], "setting_a", episodes=2, out=folder / "evaluation.json", workers=0, tracking=False,
                 progress=False)
    return root


@pytest.fixture
def _threads():
    """Some scripts set torch's thread count for themselves: the next test starts from one thread again."""
    import torch

    yield
    torch.set_num_threads(1)


def test_every_benchmark_has_a_case():
    assert sorted(p.name for p in BENCHMARKS.glob("*.py")) == sorted(CASES)


@pytest.mark.slow(seconds=1)  # each: the module's 12 s are the shared run (7 s) and nine scripts of under 1 s
@pytest.mark.parametrize("script", sorted(CASES))
def test_the_benchmark_runs_on_a_tiny_input(script, sweep, monkeypatch, capsys, _threads):
    args, printed = CASES[script]
    given = {"run": str(sweep / "cells" / CELL / "model"), "sweep": str(sweep)}
    monkeypatch.setattr(sys, "argv", [str(BENCHMARKS / script), *(a.format(**given) for a in args)])
    try:
        runpy.run_path(str(BENCHMARKS / script), run_name="__main__")
    except SystemExit as exc:
        assert exc.code in (0, None), exc.code
    assert printed in capsys.readouterr().out
