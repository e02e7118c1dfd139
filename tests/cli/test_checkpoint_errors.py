"""Checkpoint errors: whole sentences, no advice to load with weights_only=False, the tensor named."""

from __future__ import annotations

import pytest
import torch

import aehrl_core as ae
from aehrl_core.errors import ArgumentError, CheckpointError
from aehrl_core.planning.decoding import Decoding
from helpers import EXAMPLES, TINY, assert_one_line_error, run_cli

CONTEXT = EXAMPLES / "03-setting-a-random-plan.context.json"


class _Payload:
    pass


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("ck") / "m"
    return ae.train_model("hrl2", "setting_a", iterations=1, seed=0, out=out, tracking=False, overrides=TINY,
                          progress=False).out


def _copy(trained, tmp_path):
    import shutil

    return shutil.copytree(trained, tmp_path / "m")


def test_shape_mismatch_names_the_tensor(trained, tmp_path):
    out = _copy(trained, tmp_path)
    weights = torch.load(out / "model.pt", weights_only=True)
    key = next(iter(weights))
    weights[key] = torch.zeros(*(s + 1 for s in weights[key].shape))
    torch.save(weights, out / "model.pt")
    with pytest.raises(CheckpointError, match=f"tensor '{key}' has shape"):
        ae.load_policy(out)
    assert_one_line_error(run_cli("assign", out, CONTEXT), f"tensor '{key}'", "needs (")


def test_missing_and_unknown_tensors_are_counted(trained, tmp_path):
    out = _copy(trained, tmp_path)
    weights = torch.load(out / "model.pt", weights_only=True)
    weights.pop(next(iter(weights)))
    weights["stray.weight"] = torch.zeros(1)
    torch.save(weights, out / "model.pt")
    assert_one_line_error(run_cli("assign", out, CONTEXT), "1 tensor(s) of", "missing", "'stray.weight'")


@pytest.mark.parametrize("content", [b"", b"hello", "pickle"])
def test_unloadable_weights_are_whole_sentences_without_torchs_advice(trained, tmp_path, content):
    out = _copy(trained, tmp_path)
    if content == "pickle":
        torch.save({"w": _Payload()}, out / "model.pt")
    else:
        (out / "model.pt").write_bytes(content)
    proc = run_cli("assign", out, CONTEXT)
    assert_one_line_error(proc, "model.pt")
    assert "weights_only" not in proc.stderr and proc.stderr.rstrip().endswith((")", "code"))
    if content == "pickle":
        assert "_Payload" in proc.stderr and "refused to load" in proc.stderr


def test_bad_meta_is_positioned(trained, tmp_path):
    out = _copy(trained, tmp_path)
    (out / "model.yaml").write_text("format: [aehrl\n")
    assert_one_line_error(run_cli("assign", out, CONTEXT), "model.yaml:", "invalid YAML")


def test_assign_samples_below_one_is_refused(trained):
    policy = ae.load_policy(trained)
    for bad in (0, -2):
        with pytest.raises(ArgumentError, match="samples must be at least 1"):
            policy.assign(CONTEXT, Decoding(samples=bad))
    assert_one_line_error(run_cli("assign", trained, CONTEXT, "--samples", "0"), "--samples must be at least 1")
