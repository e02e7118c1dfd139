"""The reproduction's sweep files (issue 14): they validate, and every model of a setting trains on the same
budget in simulated plans (iterations x contexts per iteration x plans per context, no imitation warm start).

Each cell's trainer config is rebuilt the way a cell builds it: its hierarchy's ``trainer:`` block, then the
sweep's overrides and iterations on top (``aehrl_core.train.run.resolve_trainer``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.config.loader import parse_text
from aehrl_core.config.sweep import load_sweep, plan_cells
from aehrl_core.plugins import default_plugins
from aehrl_core.train.run import resolve_trainer

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
MODELS = {"aehrl4", "aehrl3", "aehrl2", "athrl4", "hrl4", "atrl"}
#: the issue's minimum seeds per model and setting
SEEDS = {"a": {"aehrl4": 5, "athrl4": 5, "hrl4": 5, "atrl": 5, "aehrl3": 3, "aehrl2": 3},
         "b": dict.fromkeys(MODELS, 3), "c": dict.fromkeys(MODELS, 3)}


def _budget(cell, plugins) -> tuple[int, int]:
    """``(simulated plans, imitation iterations)`` of one training cell, from its effective trainer config."""
    hierarchy = load_hierarchy(parse_text(cell.hierarchy_text, cell.hierarchy), plugins=plugins)
    overrides = {**cell.trainer, **({"iterations": cell.iterations} if cell.iterations else {})}
    _, config = resolve_trainer(hierarchy.trainer.type, hierarchy.trainer.params, overrides, plugins)
    return config.iterations * config.batch_contexts * config.samples_per_context, config.imitation.iterations


@pytest.mark.parametrize("setting", ["a", "b", "c"])
def test_reproduce_sweep_validates_with_equal_budgets(setting, tmp_path):
    plugins = default_plugins()
    config, base = load_sweep(EXPERIMENTS / f"reproduce_{setting}.yaml", plugins=plugins)
    cells = plan_cells(config, base=base, out=tmp_path, plugins=plugins)
    train = [c for c in cells if c.kind == "train"]
    assert {c.setting for c in cells} == {f"setting_{setting}"}
    seeds = {m: sorted(c.seed for c in train if c.id.startswith(f"{m}-")) for m in MODELS}
    assert all(len(seeds[m]) >= n for m, n in SEEDS[setting].items()), seeds
    assert {c.id.split("-")[0] for c in train} == MODELS
    budgets = {c.id: _budget(c, plugins) for c in train}
    assert len(set(budgets.values())) == 1, budgets  # one budget for every model and seed
    plans, imitation = next(iter(budgets.values()))
    assert plans > 0 and imitation == 0
    baselines = [c.baseline for c in cells if c.kind == "baseline"]
    assert "random" in baselines and "greedy" in baselines  # RA, and a reference for every setting
    assert {(c.episodes, c.eval_seed) for c in cells} == {(500, 0)}  # the same contexts for every contender
