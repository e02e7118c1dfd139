"""Learning curves across seeds (``aehrl plot curves``, a sweep's ``compare/<setting>/curves.png``): the plans
and seconds of each validation, counted by hand, and the mean and band over seeds, computed by hand."""

from __future__ import annotations

import json

import pytest
import yaml

from aehrl_core.errors import AehrlError
from aehrl_core.pictures.training import curve_points, learning_curves, run_curves
from aehrl_core.train import checkpoint as ck
from helpers import assert_one_line_error, run_cli

#: one warm-start iteration (4 contexts x a teacher of 10 simulations), then PPO (4 contexts x 2 samples)
TRAINER = {"type": "ppo", "batch_contexts": 4, "samples_per_context": 2, "threads": 1, "workers": 0,
           "imitation": {"iterations": 1, "budget": 10, "cache": None}}
HISTORY = [
    {"iteration": 0, "time/teacher_s": 1.0, "time/rollout_s": 0.5, "time/update_s": 2.0, "train/score_mean": 1.0},
    {"iteration": 1, "time/rollout_s": 1.0, "time/simulate_s": 0.25, "time/update_s": 3.0, "time/forward_s": 1.0,
     "time/backward_s": 2.0, "train/score_mean": 2.0, "val/score_mean": 500.0},
    {"iteration": 2, "time/rollout_s": 1.0, "time/simulate_s": 0.25, "time/update_s": 3.0, "train/score_mean": 3.0},
    {"iteration": 3, "time/rollout_s": 2.0, "time/simulate_s": 0.5, "time/update_s": 3.5, "train/score_mean": 4.0,
     "val/score_mean": 540.0},
]


def test_plans_and_seconds_up_to_each_validation_counted_by_hand():
    # plans: 4 x 10 (teacher), then 4 x 2 per PPO iteration; seconds: teacher + rollout + simulate + update
    # (forward and backward are parts of the update, counted once): 3.5, 4.25, 4.25 and 6.0 s
    assert curve_points({"trainer": TRAINER}, HISTORY) == [(48, 7.75, 500.0), (64, 18.0, 540.0)]
    ppo_only = {**TRAINER, "imitation": {"iterations": 0, "budget": 10}}
    assert curve_points({"trainer": ppo_only}, HISTORY) == [(16, 7.75, 500.0), (32, 18.0, 540.0)]


def test_seeds_make_a_mean_line_and_a_one_std_band(tmp_path):
    runs = [{"model": "AeHRL4", "seed": 0, "points": [(48, 7.0, 500.0), (64, 19.0, 540.0)]},
            {"model": "AeHRL4", "seed": 1, "points": [(48, 9.0, 520.0), (64, 21.0, 520.0), (80, 30.0, 600.0)]},
            {"model": "AtRL", "seed": 0, "points": [(48, 5.0, 450.0)]}]
    picture = learning_curves(runs, tmp_path / "c.png")
    assert picture.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ae, at = picture.data["lines"]["AeHRL4"], picture.data["lines"]["AtRL"]
    assert ae["seeds"] == [0, 1] and ae["plans"] == [48, 64]  # cut to the validations both seeds reached
    assert ae["seconds"] == [8.0, 20.0] and ae["mean"] == [510.0, 530.0]
    assert ae["std"] == pytest.approx([200 ** 0.5, 200 ** 0.5])  # sample std of (500, 520) and (540, 520)
    assert at == {"seeds": [0], "plans": [48], "seconds": [5.0], "mean": [450.0], "std": [0.0]}  # no band
    with pytest.raises(AehrlError, match="no validation score"):
        learning_curves([{"model": "HRL2", "seed": 0, "points": []}], tmp_path / "none.png")


def _run(folder, *, model="AeHRL4", seed=0, setting="setting_a", trainer=TRAINER, history=HISTORY):
    folder.mkdir(parents=True)
    meta = {"format": ck.FORMAT, "model": model, "setting": setting, "seed": seed, "hierarchy": {}, "scenario": {},
            "trainer": trainer}
    (folder / ck.META).write_text(yaml.safe_dump(meta))
    (folder / ck.HISTORY).write_text("".join(json.dumps(row) + "\n" for row in history))
    return folder


def test_only_seeds_of_one_configuration_share_a_line(tmp_path):
    a0 = _run(tmp_path / "a0")
    a1 = _run(tmp_path / "a1", seed=1, trainer={**TRAINER, "threads": 2, "workers": 2})  # speed only: a seed
    b0 = _run(tmp_path / "b0", trainer={**TRAINER, "samples_per_context": 4})  # another configuration
    runs = run_curves([a0, a1, b0])["setting_a"]
    assert [(r["model"], r["seed"]) for r in runs] == [("AeHRL4 (a0)", 0), ("AeHRL4 (a0)", 1), ("AeHRL4 (b0)", 0)]
    assert runs[2]["points"] == [(56, 7.75, 500.0), (88, 18.0, 540.0)]
    assert [r["model"] for r in run_curves([a0, a1])["setting_a"]] == ["AeHRL4", "AeHRL4"]


def test_the_command_draws_one_setting_and_refuses_the_rest_in_one_line(tmp_path):
    a0, a1 = _run(tmp_path / "a0"), _run(tmp_path / "a1", seed=1)
    done = run_cli("plot", "curves", a0, a1, "--out", tmp_path / "c.png")
    assert done.returncode == 0 and (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    b = _run(tmp_path / "b", setting="setting_b")
    assert_one_line_error(run_cli("plot", "curves", a0, b, "--out", tmp_path / "d.png"),
                          "of 2 settings (setting_a, setting_b)", "one setting at a time")
    broken = _run(tmp_path / "broken")
    (broken / ck.HISTORY).write_text('{"iteration": 0}\nnot json\n')
    assert_one_line_error(run_cli("plot", "curves", broken, "--out", tmp_path / "e.png"),
                          f"{broken / ck.HISTORY}:2:", "not a JSON line")
    (tmp_path / "empty").mkdir()
    assert_one_line_error(run_cli("plot", "curves", tmp_path / "empty", "--out", tmp_path / "f.png"),
                          "not a checkpoint directory")
    assert not any((tmp_path / name).exists() for name in ("d.png", "e.png", "f.png"))
