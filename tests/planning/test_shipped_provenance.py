"""The shipped planner is reproducible: on the kind of machine its provenance names, the commands it gives train the
same first iterations, digit for digit (training curves are exact on one machine and differ across processors, so
elsewhere there is nothing to compare). Where the provenance names several commands (``A && B``: B fine-tunes what A
trained), the first is rerun: its first iterations are the provenance's."""

from __future__ import annotations

import json
import shlex

import pytest

from aehrl_core.planning.planners import load_provenance, planner, this_machine
from aehrl_core.plugins import default_plugins
from helpers import run_cli

FIRST = 3  #: iterations rerun (the shipped run's rows for them are in its provenance)


def _shipped():
    return load_provenance(planner(default_plugins().planners, "wp1").folder)


def _commands(command: str) -> list[list[str]]:
    return [shlex.split(part) for part in command.split("&&")]


def test_the_provenance_names_a_command_its_machine_and_its_first_iterations():
    prov = _shipped()
    for words in _commands(prov.command):
        assert words[:2] == ["aehrl", "train"] and words[words.index("--seed") + 1] == str(prov.seed)
    assert prov.trained.cpu and prov.trained.torch
    assert [row["iteration"] for row in prov.trained.first_iterations[:FIRST]] == list(range(FIRST))


@pytest.mark.slow(seconds=30)
def test_its_command_trains_its_first_iterations_again(tmp_path):
    prov = _shipped()
    if (prov.trained.cpu, prov.trained.torch) != this_machine():
        pytest.skip(f"trained on {prov.trained.cpu} with torch {prov.trained.torch}; this is {this_machine()}")
    words = _commands(prov.command)[0][2:]
    out = tmp_path / "run"
    done = run_cli("train", *words, "--iterations", str(FIRST), "--out", str(out), "--no-tracking", "--quiet",
                   "--set", "validation_contexts=2")  # validation only at the end, on a set of its own
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    for got, want in zip(rows, prov.trained.first_iterations[:FIRST], strict=True):
        assert {k: got[k] for k in want} == want, got["iteration"]
