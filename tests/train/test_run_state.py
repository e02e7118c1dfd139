"""aehrl_core/train/run_folder.py: a run's description and progress as typed values, and what checkpoint.pt holds."""

from __future__ import annotations

import json

from aehrl_core.train.run_folder import FORMAT, RunMeta, RunState


def test_a_run_state_reads_back_what_it_wrote_and_counts_its_iterations():
    state = RunState([{"iteration": 0, "train/score_mean": 1.0}, {"iteration": 1, "train/score_mean": 2.0}],
                     {"iteration": 2, "val/score_mean": 3.0}, "abc", finished=True)
    assert RunState.from_json(state.to_json()) == state and state.iterations == 2
    assert json.loads(state.to_json()) == {"history": state.history, "best": state.best, "run_id": "abc",
                                           "finished": True}


def test_a_checkpoint_written_before_finished_was_saved_reads_as_unfinished():
    saved = json.dumps({"history": [], "best": None, "run_id": "r1"})
    assert RunState.from_json(saved) == RunState([], None, "r1", finished=False)


def test_the_model_yaml_of_a_run_has_its_description_then_its_iteration():
    meta = RunMeta("AeHRL4", "setting_a", 0, {"name": "AeHRL4"}, {"type": "ppo"}, {"name": "setting_a"}, {"aehrl": "1"})
    doc = meta.document(3, {"iteration": 3, "val/score_mean": 1.5}, "2026-01-01T00:00:00+00:00")
    assert list(doc) == ["format", "model", "setting", "seed", "hierarchy", "trainer", "scenario", "versions",
                         "iteration", "validation", "created"] and doc["format"] == FORMAT
    meta.init, meta.tracking = "runs/a", {"run_id": "r"}
    assert list(meta.document(0, None, "t"))[8:10] == ["init", "tracking"]
