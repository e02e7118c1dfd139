"""Sweep files (``experiments/*.yaml``): a grid of hierarchies x scenarios x seeds, its budgets and baselines.

Validated like every config: strict structure first, then (with the plugins as validation context)
the cross-checks, every error at ``file:line:col key``: hierarchy and scenario files exist,
baselines are registered, trainer overrides are parameters of the trainer, cell ids are unique.
Hierarchy files are only found here, not validated: each cell loads its own, so one broken model
fails its own cells and not the whole sweep (``aehrl validate hierarchies/*.yaml`` checks them).

:func:`plan_cells` turns a sweep into its cells: one per hierarchy x scenario x seed (train, then
evaluate) and one per baseline x scenario (evaluate), each with a fixed folder under the sweep's.
"""

from __future__ import annotations

import string
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from pydantic import BeforeValidator, Field, ValidationInfo, model_validator

from aehrl_core.config.bundled import known_names
from aehrl_core.config.hierarchy import hierarchy_path
from aehrl_core.config.loader import Document, read_document, validate
from aehrl_core.config.parts import PartSpec, resolve
from aehrl_core.config.scenario import load_scenario_config, scenario_path
from aehrl_core.domain.base import StrictModel
from aehrl_core.errors import AehrlError, LocatedValueError
from aehrl_core.plugins import default_plugins, nearest
from aehrl_core.train.run_folder import META, WEIGHTS

_SUFFIXES = (".yaml", ".yml", ".json")
#: trainer settings a cell must keep: cells are Ray tasks of one CPU (no process pools inside a task)
CELL_TRAINER = {"workers": 0, "threads": 1}


def _entry(value: Any) -> Any:
    return {"hierarchy": value} if isinstance(value, str) else value


class HierarchyEntry(StrictModel):
    """A model of the grid: ``aehrl4``, or ``{hierarchy: aehrl4, iterations: 300}``."""

    hierarchy: str = Field(min_length=1, description="a model name (aehrl4) or a hierarchy file, relative to the "
                                                     "sweep file")
    iterations: int | None = Field(None, ge=1, description="PPO iterations of this model (default: the sweep's)")


class Grid(StrictModel):
    """What is crossed: every hierarchy is trained on every scenario with every seed."""

    hierarchies: list[Annotated[HierarchyEntry, BeforeValidator(_entry)]] = Field(min_length=1)
    scenarios: list[str] = Field(min_length=1, description="setting names (setting_a) or scenario files")
    seeds: list[Annotated[int, Field(ge=0)]] = Field(min_length=1, description="training seeds")


class EvaluationConfig(StrictModel):
    """How every cell is evaluated: the same contexts for every model and baseline of a setting."""

    episodes: int = Field(500, ge=2, description="evaluation contexts per cell")
    seed: int = Field(0, ge=0, description="evaluation stream seed")
    baselines: list[str] = Field(default_factory=list, description="random, greedy, local_search@BUDGET, ...: "
                                                                   "one cell per baseline and setting")
    pictures: bool = Field(True, description="log each evaluation run's pictures (timeline, map, attention) to "
                                             "MLflow; false skips drawing them")


class SweepConfig(StrictModel):
    """A sweep: its grid, the training budget and trainer overrides of every cell, evaluation, retries."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$",
                      description="names the sweep in MLflow (tag aehrl.sweep) and its default folder")
    description: str = ""
    grid: Grid
    iterations: int | None = Field(None, ge=1, description="PPO iterations of every cell (default: each "
                                                           "hierarchy's trainer setting)")
    trainer: dict[str, Any] = Field(default_factory=dict,
                                    description="trainer parameters applied to every cell ({batch_contexts: 4, "
                                                "...}); 'type' defaults to ppo")
    evaluation: EvaluationConfig = EvaluationConfig()
    retries: int = Field(1, ge=0, le=10, description="times a failed cell is tried again before it is reported")
    out: str | None = Field(None, description="output folder (default: sweeps/<name>), relative to the working "
                                              "directory")
    init: str | None = Field(None, min_length=1,
                             description="start every model from a trained run of the same model and seed (a "
                                         "fine-tune, as aehrl train --init): its folder, {model} and {seed} filled "
                                         "in per cell, relative to the working directory, e.g. "
                                         "sweeps/reproduce_a/cells/{model}-setting_a-s{seed}/model")

    @property
    def trainer_type(self) -> str:
        return str(self.trainer.get("type", "ppo"))

    @property
    def trainer_params(self) -> dict[str, Any]:
        """The overrides every cell trains with (one CPU: no simulator processes, one torch thread)."""
        return {**{k: v for k, v in self.trainer.items() if k != "type"}, **CELL_TRAINER}

    @model_validator(mode="after")
    def _cross_checks(self, info: ValidationInfo) -> SweepConfig:
        context = info.context or {}
        plugins, base = context.get("plugins"), context.get("base")
        ids: dict[str, int] = {}
        for n, entry in enumerate(self.grid.hierarchies):
            stem = hierarchy_id(entry.hierarchy)
            if stem in ids:
                raise LocatedValueError(("grid", "hierarchies", n), f"'{entry.hierarchy}' gives the same cell ids as "
                                                                    f"grid.hierarchies[{ids[stem]}] ({stem})")
            ids[stem] = n
            if base is not None and not hierarchy_file(entry.hierarchy, base).is_file():
                hint = nearest(entry.hierarchy, known_hierarchies())
                raise LocatedValueError(("grid", "hierarchies", n),
                                        f"no hierarchy file or model named '{entry.hierarchy}'{hint}")
        _unique(self.grid.seeds, ("grid", "seeds"), "seed")
        if self.init is not None:
            _check_init(self, context.get("check_init", False))
        _unique(self.grid.scenarios, ("grid", "scenarios"), "scenario")
        _unique(self.evaluation.baselines, ("evaluation", "baselines"), "baseline")
        for key, value in CELL_TRAINER.items():
            if key in self.trainer and self.trainer[key] != value:
                raise LocatedValueError(("trainer", key), f"cells are Ray tasks of one CPU: {key} must be {value}")
        if "iterations" in self.trainer:
            raise LocatedValueError(("trainer", "iterations"), "set iterations at the top level or per hierarchy")
        if plugins is None:
            return self
        for n, listed in enumerate(self.evaluation.baselines):
            name, _, budget = listed.partition("@")
            if problem := plugins.baselines.problem(name):
                raise LocatedValueError(("evaluation", "baselines", n), problem)
            if budget and not budget.isdigit():
                raise LocatedValueError(("evaluation", "baselines", n),
                                        "the budget after @ must be a whole number of simulator calls")
        resolve(PartSpec.model_validate({"type": self.trainer_type, **self.trainer_params}), plugins.trainers,
                ("trainer",))
        if base is not None:
            names: dict[str, int] = {}
            for n, name in enumerate(self.grid.scenarios):
                try:
                    config = load_scenario_config(scenario_file(name, base), plugins)
                except AehrlError as exc:
                    raise LocatedValueError(("grid", "scenarios", n), str(exc)) from None
                if config.name in names:
                    raise LocatedValueError(("grid", "scenarios", n), f"setting '{config.name}' is also "
                                                                      f"grid.scenarios[{names[config.name]}]")
                names[config.name] = n
        return self


#: the placeholders of ``init``
INIT_FIELDS = ("model", "seed")


def init_folder(template: str, model: str, seed: int) -> Path:
    """The run a cell of ``model`` and ``seed`` starts from: the sweep's ``init`` filled in, made absolute."""
    return Path(template.format(model=model, seed=seed)).resolve()


def _check_init(config: SweepConfig, exists: bool) -> None:
    """``init``'s placeholders; with ``exists`` also that every cell's run is there (a sweep about to start)."""
    try:
        names = {name for _, name, _, _ in string.Formatter().parse(config.init) if name is not None}
    except ValueError as exc:
        raise LocatedValueError(("init",), f"not a folder template: {exc} (a literal brace is written twice)") \
            from None
    if unknown := sorted(names - set(INIT_FIELDS)):
        raise LocatedValueError(("init",), f"unknown placeholder {{{unknown[0]}}} (known: {{model}}, {{seed}}; "
                                           "a literal brace is written twice)")
    if "seed" not in names or "model" not in names:
        missing = "{model}" if "model" not in names else "{seed}"
        raise LocatedValueError(("init",), f"needs {missing}: every model and seed starts from its own run")
    if not exists:
        return
    for model in (hierarchy_id(entry.hierarchy) for entry in config.grid.hierarchies):
        for seed in config.grid.seeds:
            folder = init_folder(config.init, model, seed)
            if not ((folder / META).is_file() and (folder / WEIGHTS).is_file()):
                raise LocatedValueError(("init",), f"no trained run of {model}, seed {seed} at {folder} (its {META} "
                                                   f"and {WEIGHTS}): run the sweep that trains it first")


def _unique(values: list, loc: tuple[str, ...], what: str) -> None:
    seen: dict[Any, int] = {}
    for n, value in enumerate(values):
        if value in seen:
            raise LocatedValueError(loc + (n,), f"{what} {value!r} is listed twice "
                                                f"(first at {loc[-1]}[{seen[value]}])")
        seen[value] = n


def _is_file_name(name: str) -> bool:
    return name.endswith(_SUFFIXES) or "/" in name


def hierarchy_file(name: str, base: Path) -> Path:
    """A hierarchy entry as a file: a path relative to the sweep file, or a model name (``aehrl4``)."""
    return (Path(base) / name) if _is_file_name(name) else hierarchy_path(name)


def hierarchy_id(name: str) -> str:
    """The model's part of a cell id: ``aehrl4`` for ``aehrl4`` and for ``models/aehrl4.yaml``."""
    return Path(name).stem.lower() if _is_file_name(name) else name.lower()


def known_hierarchies() -> list[str]:
    return known_names("hierarchies")


def scenario_file(name: str, base: Path) -> Path:
    """A scenario entry as a file: a path relative to the sweep file, or a setting name (``setting_a``)."""
    return (Path(base) / name) if _is_file_name(name) else scenario_path(name)


def load_sweep(source: str | Path | Document, *, plugins=None, check_init: bool = False) -> tuple[SweepConfig, Path]:
    """A validated sweep and the folder its relative paths start from.

    ``check_init``: also that every run ``init`` names is there (the sweep is about to start; a sweep file
    whose models come from another sweep's still validates before that sweep has run).
    """
    doc = source if isinstance(source, Document) else read_document(source)
    base = Path(doc.source).resolve().parent
    config = validate(SweepConfig, doc, context={"plugins": plugins or default_plugins(), "base": base,
                                                 "check_init": check_init})
    return config, base


@dataclass(frozen=True)
class Cell:
    """One Ray task of a sweep: train a hierarchy and evaluate it, or evaluate a baseline, on one setting."""

    id: str
    setting: str
    scenario: dict[str, Any]  #: the scenario config as data (validated where the sweep was read)
    out: str  #: this cell's own folder: it resumes from what it finds there
    episodes: int
    eval_seed: int
    hierarchy: str | None = None  #: hierarchy file; its text travels with the cell (no shared disk needed)
    hierarchy_text: str | None = None
    seed: int | None = None
    iterations: int | None = None
    trainer_type: str = "ppo"
    trainer: dict[str, Any] = field(default_factory=dict)
    baseline: str | None = None
    pictures: bool = True  #: the evaluation runs' pictures logged to MLflow
    #: the run this cell's model starts from (the sweep's ``init``): its folder, and its files' contents, which
    #: travel with the cell (read when the cell is planned, so no shared disk is needed)
    init: str | None = None
    init_files: dict[str, bytes] | None = None

    @property
    def kind(self) -> str:
        return "train" if self.hierarchy is not None else "baseline"


def _init(config: SweepConfig, model: str, seed: int, *, read: bool) -> dict[str, Any]:
    if config.init is None:
        return {}
    folder = init_folder(config.init, model, seed)
    files = {name: (folder / name).read_bytes() for name in (META, WEIGHTS)} if read else None
    return {"init": str(folder), "init_files": files}


def plan_cells(config: SweepConfig, *, base: Path, out: Path, plugins=None, read_init: bool = False) -> list[Cell]:
    """Every cell of the sweep in grid order: per setting, each model x seed, then each baseline.

    ``read_init``: read the files of the runs the sweep's ``init`` names into the cells (to run them).
    """
    plugins = plugins or default_plugins()
    cells = []
    for name in config.grid.scenarios:
        scenario = load_scenario_config(scenario_file(name, base), plugins)
        common = {"setting": scenario.name, "scenario": scenario.model_dump(mode="json"),
                  "episodes": config.evaluation.episodes, "eval_seed": config.evaluation.seed,
                  "pictures": config.evaluation.pictures}
        for entry in config.grid.hierarchies:
            path = hierarchy_file(entry.hierarchy, base)
            text = path.read_text(encoding="utf-8")
            model = hierarchy_id(entry.hierarchy)
            for seed in config.grid.seeds:
                cell_id = f"{model}-{scenario.name}-s{seed}"
                cells.append(Cell(cell_id, out=str(Path(out) / "cells" / cell_id), hierarchy=str(path),
                                  hierarchy_text=text, seed=seed, iterations=entry.iterations or config.iterations,
                                  trainer_type=config.trainer_type, trainer=config.trainer_params,
                                  **_init(config, model, seed, read=read_init), **common))
        for listed in config.evaluation.baselines:
            cell_id = f"{listed}-{scenario.name}"
            cells.append(Cell(cell_id, out=str(Path(out) / "cells" / cell_id), baseline=listed, **common))
    return cells
