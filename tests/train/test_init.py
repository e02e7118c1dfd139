"""``aehrl train --init RUN``: a new run starting from another run's best weights (a fine-tune)."""

from __future__ import annotations

import pytest
import torch
import yaml

import aehrl_core as ae
from helpers import TINY, assert_one_line_error, run_cli


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    out = tmp_path_factory.mktemp("init") / "a"
    return ae.train_model("aehrl4", "setting_a", iterations=1, seed=0, out=out, tracking=False, overrides=TINY,
                          progress=False).out


def _weights(run):
    return torch.load(run / "model.pt", weights_only=True)


def test_a_fine_tune_starts_from_the_runs_best_weights_on_another_setting(source, tmp_path):
    frozen = {**TINY, "lr": 1e-12}  # steps too small to move a weight: the result is where the run started
    tuned = ae.train_model("aehrl4", "setting_c", iterations=1, seed=1, out=tmp_path / "c", tracking=False,
                           overrides=frozen, init=source, progress=False).out
    fresh = ae.train_model("aehrl4", "setting_c", iterations=1, seed=1, out=tmp_path / "f", tracking=False,
                           overrides=frozen, progress=False).out
    want, got, other = _weights(source), _weights(tuned), _weights(fresh)
    assert all(torch.allclose(got[k], want[k], atol=1e-8) for k in want)
    assert not all(torch.allclose(other[k], want[k], atol=1e-3) for k in want)  # seed 1 builds other weights
    meta = yaml.safe_load((tuned / "model.yaml").read_text())
    assert meta["init"] == str(source) and meta["setting"] == "setting_c"


def test_bad_inits_are_one_line_errors_and_write_nothing(source, tmp_path):
    out = tmp_path / "run"
    cases = [
        (["aehrl4", "--init", tmp_path / "nowhere"], ["nowhere", "not a checkpoint directory"]),
        (["hrl4", "--init", source], ["model.pt", "weights do not fit HRL4"]),
        (["--resume", source, "--init", source], ["--resume continues a run, --init starts one"]),
    ]
    for args, fragments in cases:
        assert_one_line_error(run_cli("train", *args, "--out", out, "--no-tracking", "--quiet"), *fragments)
        assert not out.exists()
