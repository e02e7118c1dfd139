"""A sweep's ``init``: every model starts from its own trained run of the same seed (a fine-tune per cell)."""

from __future__ import annotations

import pytest
import torch
import yaml

import aehrl_core as ae
from aehrl_core.config.scenario import rebuild_scenario
from aehrl_core.config.sweep import load_sweep, plan_cells
from aehrl_core.errors import ConfigError
from aehrl_core.plugins import default_plugins
from aehrl_core.sweep.cell import _train_cell
from helpers import TINY, assert_one_line_error, run_cli

SWEEP = """name: fine
grid:
  hierarchies: [hrl2]
  scenarios: [setting_b]
  seeds: [3]
iterations: 1
trainer: {{batch_contexts: 2, samples_per_context: 2, minibatch: 4, epochs: 1, validation_contexts: 2,
          validate_every: 1, lr: 1.0e-12, imitation: {{iterations: 0}}}}
init: {init}
evaluation: {{episodes: 2, baselines: []}}
"""


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A trained hrl2 of seed 3 on setting (a), where the sweep's template finds it."""
    root = tmp_path_factory.mktemp("from")
    ae.train_model("hrl2", "setting_a", iterations=1, seed=3, out=root / "hrl2-s3", tracking=False, overrides=TINY,
                   progress=False)
    return root


@pytest.mark.parametrize("init, message", [
    ("runs/{model}-{seeds}", "unknown placeholder {seeds}"),
    ("runs/{model}", "needs {seed}"),
    ("runs/s{seed}", "needs {model}"),
    ("'runs/{model}-{seed'", "not a folder template"),
])
def test_bad_init_templates_point_at_the_line(tmp_path, init, message):
    path = tmp_path / "bad.yaml"
    path.write_text(SWEEP.format(init=init))
    with pytest.raises(ConfigError) as err:
        load_sweep(path)
    assert f"{path}:9:7 init" in str(err.value) and message in str(err.value)


def test_a_missing_run_stops_the_sweep_before_it_writes_anything(tmp_path, source):
    path = tmp_path / "fine.yaml"
    path.write_text(SWEEP.format(init=f"{source}/{{model}}-s{{seed}}").replace("seeds: [3]", "seeds: [3, 4]"))
    load_sweep(path)  # the file itself is valid: its runs may come from a sweep that has not run yet
    with pytest.raises(ConfigError, match=r"9:7 init: no trained run of hrl2, seed 4 at .*hrl2-s4"):
        load_sweep(path, check_init=True)
    out = tmp_path / "out"
    assert_one_line_error(run_cli("sweep", path, "--out", out), f"{path}:9:7 init", "hrl2, seed 4",
                          "run the sweep that trains it first")
    assert not out.exists()


def test_each_cell_starts_from_its_own_run(tmp_path, source, mlflow_store):
    path = tmp_path / "fine.yaml"
    path.write_text(SWEEP.format(init=f"{source}/{{model}}-s{{seed}}"))
    plugins = default_plugins()
    config, base = load_sweep(path, plugins=plugins, check_init=True)
    assert plan_cells(config, base=base, out=tmp_path / "plan", plugins=plugins)[0].init_files is None  # unread
    (cell,) = plan_cells(config, base=base, out=tmp_path / "out", plugins=plugins, read_init=True)
    assert cell.init == str(source / "hrl2-s3") and set(cell.init_files) == {"model.yaml", "model.pt"}
    scenario = rebuild_scenario(cell.scenario, plugins)
    _train_cell(cell, scenario, mlflow_store(), {}, plugins)
    model = tmp_path / "out" / "cells" / "hrl2-setting_b-s3" / "model"
    want = torch.load(source / "hrl2-s3" / "model.pt", weights_only=True)
    got = torch.load(model / "model.pt", weights_only=True)
    assert all(torch.allclose(got[k], want[k], atol=1e-8) for k in want)  # lr 1e-12: still where it started
    meta = yaml.safe_load((model / "model.yaml").read_text())
    assert meta["init"] == str(model.parent / "init") and meta["setting"] == "setting_b" and meta["seed"] == 3
    copied = yaml.safe_load((model.parent / "init" / "model.yaml").read_text())
    assert copied["setting"] == "setting_a" and copied["seed"] == 3  # the run it came from, as it was
