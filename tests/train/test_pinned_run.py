"""A seeded training run's first iterations, pinned by value: refactoring must leave every number as it was.

Recorded with the code before its scenario contract and import graph were reworked (two iterations of
aehrl4 on setting_a, seed 3, tiny batches, in this process). A change that moves any number is a change of
behaviour: explain it in its commit and re-record here, never loosen the tolerance.
"""

from __future__ import annotations

import json

import pytest

import aehrl_core as ae

TINY = {"batch_contexts": 4, "samples_per_context": 2, "minibatch": 4, "epochs": 1, "validation_contexts": 4,
        "validate_every": 2, "workers": 0, "threads": 1,
        "imitation.iterations": 0,  # PPO alone, as recorded (the bundled hierarchies warm-start first)
        "lookahead": False}  # sample, simulate, update in turn, as recorded (tests/train/test_lookahead.py: the other)
TIMED = ("time/", "throughput/")
PINNED = [{"iteration": 0,
           "train/score_mean": 122.79544245752794,
           "train/reward_mean": 0.09871886445596634,
           "train/score_best_of_n": 148.54655635474015,
           "train/makespan_mean": 2739.529830427813,
           "lr": 0.0005,
           "entropy_coef": 0.002999999999999999,
           "options/robot/entropy": 1.9379435777664185,
           "options/nav/entropy": 1.7897831201553345,
           "options/capture/entropy": 1.789435863494873,
           "options/detect/entropy": 1.791143774986267,
           "losses/policy": 0.0049370527267456055,
           "losses/value": 0.0,
           "losses/entropy": 1.8247644305229187,
           "train/kl": 0.000877093531016726,
           "train/clipfrac": 0.005000000004656613},
          {"iteration": 1,
           "train/score_mean": 164.86003599670184,
           "train/reward_mean": 0.1415357372678014,
           "train/score_best_of_n": 186.17997706607042,
           "train/makespan_mean": 2611.2533712949244,
           "lr": 0.000275,
           "entropy_coef": 0.002999999999999999,
           "options/robot/entropy": 1.924453854560852,
           "options/nav/entropy": 1.7813714742660522,
           "options/capture/entropy": 1.7896381616592407,
           "options/detect/entropy": 1.7894662618637085,
           "losses/policy": 0.0017416775226593018,
           "losses/value": 0.0,
           "losses/entropy": 1.8205182552337646,
           "train/kl": 0.00011616531537583796,
           "train/clipfrac": 0.0,
           "val/score_mean": -32.929692240039195,
           "val/normalised_mean": -0.02235100468589623,
           "val/makespan_mean": 3097.7635426361476,
           "val/attention_entropy/robot": 0.9961930513381958,
           "val/attention_entropy/nav": 0.9955962896347046,
           "val/attention_entropy/capture": 0.9924446940422058,
           "val/attention_entropy/detect": 0.9831939935684204}]


def test_seeded_run_gives_the_pinned_numbers(tmp_path, one_torch_thread):
    run = ae.train_model("aehrl4", "setting_a", iterations=2, seed=3, out=tmp_path / "run", tracking=False,
                        overrides=TINY, progress=False)
    rows = [json.loads(line) for line in (run.out / "metrics.jsonl").read_text().splitlines()]
    got = [{k: v for k, v in row.items() if not k.startswith(TIMED)} for row in rows]
    assert [sorted(r) for r in got] == [sorted(r) for r in PINNED]
    for row, pinned in zip(got, PINNED):
        for key, value in pinned.items():
           assert row[key] == pytest.approx(value, rel=1e-6, abs=1e-6), (row["iteration"], key)
