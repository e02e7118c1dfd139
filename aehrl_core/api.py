"""The Python API: everything the command line does, as functions.

>>> import aehrl_core as ae
>>> scenario = ae.load_scenario("setting_a")
>>> context = scenario.context("evaluation", seed=0, index=0)
>>> plan = ae.baseline("random", context, scenario=scenario, seed=1)
>>> ae.simulate(context, plan, scenario=scenario).expected  # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from aehrl_core.config.loader import Document, document_from, read_document, validate
from aehrl_core.config.scenario import ScenarioConfig, load_scenario_config
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import IndexedPlan, Plan
from aehrl_core.domain.result import SimulationResult
from aehrl_core.errors import AehrlError, ConfigError
from aehrl_core.plugins import Plugins, default_plugins

PROJECT_ROOT = Path(__file__).resolve().parent.parent
ScenarioLike = Any  # a scenario object, a ScenarioConfig, a path or a setting name
DEFAULT_SCENARIO_TYPE = "surveillance"


def scenario_path(name: str | Path) -> Path:
    """A scenario file from a path or a name (``setting_a``, ``a``) under ``./scenarios`` or the project's."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml", ".json") or path.exists():
        return path
    for folder in (Path.cwd() / "scenarios", PROJECT_ROOT / "scenarios"):
        for stem in (str(name), f"setting_{name}"):
            candidate = folder / f"{stem}.yaml"
            if candidate.exists():
                return candidate
    known = sorted({p.stem for folder in (Path.cwd() / "scenarios", PROJECT_ROOT / "scenarios")
                    if folder.is_dir() for p in folder.glob("*.yaml")})
    raise ConfigError(f"no scenario file or known scenario named '{name}' (known: {', '.join(known) or 'none'})",
                      source=str(name))


def load_scenario(spec: ScenarioLike = None, *, plugins: Plugins | None = None):
    """A configured scenario object from a file, a name, a config, or the default (``None``)."""
    plugins = plugins or default_plugins()
    if spec is not None and hasattr(spec, "simulate") and hasattr(spec, "decision_fields"):
        return spec
    if spec is None:
        cls = plugins.scenarios.get(DEFAULT_SCENARIO_TYPE)
        config = cls.Config()
    elif isinstance(spec, ScenarioConfig):
        cls, config = plugins.scenarios.get(spec.type), spec
    else:
        config = load_scenario_config(scenario_path(spec), plugins)
        cls = plugins.scenarios.get(config.type)
    return cls.from_config(config, plugins)


def _document(source: Any, kind: str) -> Document:
    if isinstance(source, Document):
        return source
    if isinstance(source, (str, Path)):
        return read_document(source)
    if isinstance(source, (dict, Context, Plan)):
        return document_from(source, f"<{kind}>")
    raise TypeError(f"expected a path, a dict or a {kind} model, got {type(source).__name__}")


def load_context(source: Any, *, scenario: ScenarioLike = None) -> Context:
    """Validate a context (path, dict or model) against the installed robot types."""
    if isinstance(source, Context):
        source = source.model_dump(mode="python")
    plugins = load_scenario(scenario).plugins
    return validate(Context, _document(source, "context"), context={"robot_types": set(plugins.robot_types.names())})


def load_plan(source: Any, context: Context, *, scenario: ScenarioLike = None) -> tuple[Plan, IndexedPlan]:
    """Validate a plan (path, dict or model) and check it against ``context``."""
    scenario = load_scenario(scenario)
    doc = _document(source.model_dump(mode="python") if isinstance(source, Plan) else source, "plan")
    plan = validate(Plan, doc)
    return plan, scenario.check(plan, context, doc)


def simulate(context: Any, plan: Any, *, scenario: ScenarioLike = None, fidelity: str | None = None,
             seed: int | None = None) -> SimulationResult:
    """Simulate ``plan`` on ``context`` (either may be a path, a dict or a model)."""
    scenario = load_scenario(scenario)
    context = load_context(context, scenario=scenario)
    _, indexed = load_plan(plan, context, scenario=scenario)
    if fidelity is not None and fidelity not in ("kinematic", "physics"):
        raise AehrlError(f"unknown fidelity '{fidelity}' (known: kinematic, physics)")
    return scenario.simulate(context, indexed, fidelity=fidelity, seed=seed)


def baseline(name: str, context: Any, *, scenario: ScenarioLike = None, seed: int = 0,
             budget: int | None = None) -> Plan:
    """A plan from the registered baseline ``name`` (``random``, ``greedy``, ``local_search``, ...)."""
    scenario = load_scenario(scenario)
    context = load_context(context, scenario=scenario)
    planner = scenario.plugins.baselines.get(name)
    return planner(scenario, context, seed=seed, budget=budget)


def generate(scenario: ScenarioLike, *, seed: int, count: int, split: str = "evaluation",
             start: int = 0) -> Iterable[Context]:
    """``count`` contexts of the ``split`` stream under ``seed``."""
    return load_scenario(scenario).contexts(split, seed, count, start)


def dump_data(data: Any, path: str | Path) -> None:
    """Write JSON (``.json``) or YAML atomically: a reader never sees half a file."""
    path = Path(path)
    text = (json.dumps(data, indent=1) + "\n" if path.suffix.lower() == ".json"
            else yaml.safe_dump(data, sort_keys=False))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
