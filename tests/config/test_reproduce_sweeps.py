"""The reproduction's sweep files: they validate, and every model of a setting trains on the same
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
#: the minimum seeds per model and setting (docs/results.md)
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



def test_c_starts_every_model_from_scratch(tmp_path):
    plugins = default_plugins()
    config, base = load_sweep(EXPERIMENTS / "reproduce_c.yaml", plugins=plugins)
    assert config.init is None
    assert all(c.init is None for c in plan_cells(config, base=base, out=tmp_path, plugins=plugins))


def test_b_starts_every_model_from_its_own_setting_a_run(tmp_path, monkeypatch):
    """``init`` names, for every cell of (b), the cell of reproduce_a with the same model and seed, where
    reproduce_a run from the same working directory writes it."""
    monkeypatch.chdir(tmp_path)
    plugins = default_plugins()
    a, a_base = load_sweep(EXPERIMENTS / "reproduce_a.yaml", plugins=plugins)
    a_cells = {c.id: c for c in plan_cells(a, base=a_base, out=Path(a.out or f"sweeps/{a.name}").resolve(),
                                           plugins=plugins)}
    config, base = load_sweep(EXPERIMENTS / "reproduce_b.yaml", plugins=plugins)
    train = [c for c in plan_cells(config, base=base, out=tmp_path / "out", plugins=plugins) if c.kind == "train"]
    for cell in train:
        model, _, seed = cell.id.split("-")
        assert cell.init == str(Path(a_cells[f"{model}-setting_a-{seed}"].out) / "model"), cell.id

#: what each ablation of experiments/ablation_a.yaml changes in the default AeHRL4 (besides its name)
ABLATIONS = {
    "aehrl4_no_attention_fix": {("options", 0, "encoder", "pre_norm"): False,
                                **{("options", n, "encoder", k): False for n in (1, 2, 3)
                                   for k in ("pre_norm", "action_keys")}},
    "aehrl4_no_plan_state": {("plan_state",): False},
    "aehrl4_no_time_loads": {("options", n, "policy", "time_loads"): False for n in range(4)},
    "aehrl4_context_order": {("options", n, "policy", "order"): "context" for n in range(4)},
    "aehrl4_constant_entropy": {("trainer", "entropy_final"): None},
    "aehrl4_d10": {("embedding", "d"): 10},
    "aehrl4_paper_network": {("paper",): True},
}


def _flat(tree, path=()) -> dict[tuple, object]:
    if isinstance(tree, dict):
        return {k: v for key, sub in tree.items() for k, v in _flat(sub, (*path, key)).items()}
    if isinstance(tree, list):
        return {k: v for n, sub in enumerate(tree) for k, v in _flat(sub, (*path, n)).items()}
    return {path: tree}


def test_the_ablation_sweep_changes_one_ingredient_per_model_on_one_budget(tmp_path):
    plugins = default_plugins()
    config, base = load_sweep(EXPERIMENTS / "ablation_a.yaml", plugins=plugins)
    cells = [c for c in plan_cells(config, base=base, out=tmp_path, plugins=plugins) if c.kind == "train"]
    assert sorted({c.id.rsplit("-", 2)[0] for c in cells}) == sorted([*ABLATIONS, "aehrl4", "athrl4", "atrl"])
    assert all(sorted(c.seed for c in cells if c.id.startswith(f"{m}-")) == [0, 1] for m in ABLATIONS)
    configs = {}
    for c in cells:
        hierarchy = load_hierarchy(parse_text(c.hierarchy_text, c.hierarchy), plugins=plugins)
        _, trainer = resolve_trainer(hierarchy.trainer.type, hierarchy.trainer.params, c.trainer, plugins)
        dumped = {**hierarchy.model_dump(mode="json", exclude={"name", "description", "trainer"}),
                  "trainer": trainer.model_dump(mode="json")}
        configs[c.id.rsplit("-", 2)[0]] = _flat(dumped)
        assert trainer.imitation.iterations == 20 and trainer.validation_contexts == 128  # the default's warm start
    default = configs["aehrl4"]
    for stem, changes in ABLATIONS.items():
        differs = {k: v for k, v in configs[stem].items() if default.get(k, "missing") != v}
        differs |= {k: "missing" for k in default if k not in configs[stem]}
        assert differs == changes, stem
    keys = [("iterations",), ("batch_contexts",), ("samples_per_context",), ("imitation", "budget"), ("imitation", "steps")]
    budget = {model: tuple(v[("trainer", *key)] for key in keys) for model, v in configs.items()}
    assert len(set(budget.values())) == 1, budget  # every model, AtHRL4 and AtRL too, on the default's budget
