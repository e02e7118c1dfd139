"""The Python API: everything the command line does, as functions.

>>> import aehrl_core as ae
>>> scenario = ae.load_scenario("setting_a")
>>> context = scenario.context("evaluation", seed=0, index=0)
>>> plan = ae.baseline("random", context, scenario=scenario, seed=1)
>>> ae.simulate(context, plan, scenario=scenario).expected  # doctest: +SKIP
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from aehrl_core.config.bundled import SOURCE_ROOT
from aehrl_core.config.loader import Document, document_from, read_document, validate
from aehrl_core.config.scenario import ScenarioConfig, load_scenario_config, scenario_path  # noqa: F401 - re-exported
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import IndexedPlan, Plan
from aehrl_core.domain.result import SimulationResult
from aehrl_core.domain.scenario import Scenario, ScenarioLike
from aehrl_core.domain.streams import SPLITS
from aehrl_core.errors import ArgumentError, ConfigError
from aehrl_core.files import atomic_write
from aehrl_core.plugins import Plugins, default_plugins, nearest

PROJECT_ROOT = SOURCE_ROOT  #: the checkout's root; bundled files: aehrl_core.config.bundled
DEFAULT_SCENARIO_TYPE = "surveillance"


def load_scenario(spec: ScenarioLike = None, *, plugins: Plugins | None = None) -> Scenario:
    """A configured scenario object from a file, a name, a config, or the default (``None``)."""
    plugins = plugins or default_plugins()
    if isinstance(spec, Scenario):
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
    if isinstance(source, str) and (source.lstrip().startswith(("{", "[")) or "\n" in source):
        shown = " ".join(source.split())
        raise ConfigError(f"expected a path, a dict or a {kind} model, got text that looks like JSON or YAML "
                          f"({shown[:40]}{'...' if len(shown) > 40 else ''}): pass json.loads(text) or a file",
                          source=f"<{kind}>")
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


def _non_negative(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ArgumentError(f"{name} must be a non-negative integer, got {value!r}")


def _at_least_one(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ArgumentError(f"{name} must be at least 1, got {value!r}")


def simulate(context: Any, plan: Any, *, scenario: ScenarioLike = None, fidelity: str | None = None,
             seed: int | None = None) -> SimulationResult:
    """Simulate ``plan`` on ``context`` (either may be a path, a dict or a model).

    Raises :class:`ArgumentError` (a ``ValueError``) for a negative ``seed`` or a ``fidelity`` the scenario
    does not offer (``scenario.fidelities``).
    """
    if seed is not None:
        _non_negative("seed", seed)
    scenario = load_scenario(scenario)
    if fidelity is not None and fidelity not in scenario.fidelities:
        raise ArgumentError(f"unknown fidelity '{fidelity}'{nearest(str(fidelity), list(scenario.fidelities))} "
                            f"(known: {', '.join(scenario.fidelities)})")
    context = load_context(context, scenario=scenario)
    _, indexed = load_plan(plan, context, scenario=scenario)
    return scenario.simulate(context, indexed, fidelity=fidelity, seed=seed)


def baseline(name: str, context: Any, *, scenario: ScenarioLike = None, seed: int = 0,
             budget: int | None = None) -> Plan:
    """A plan from the registered baseline ``name`` (``random``, ``greedy``, ``local_search``, ...).

    Raises :class:`ArgumentError` (a ``ValueError``) for a negative ``seed`` or a ``budget`` below 1.
    """
    _non_negative("seed", seed)
    if budget is not None:
        _at_least_one("budget", budget)
    scenario = load_scenario(scenario)
    context = load_context(context, scenario=scenario)
    planner = scenario.plugins.baselines.get(name)
    return planner(scenario, context, seed=seed, budget=budget)


def generate(scenario: ScenarioLike, *, seed: int, count: int, split: str = "evaluation",
             start: int = 0) -> Iterable[Context]:
    """``count`` contexts of the ``split`` stream under ``seed``, drawn one at a time as they are iterated.

    The arguments are checked now, not at the first ``next()``: :class:`ArgumentError` (a ``ValueError``)
    for an unknown split or a negative seed, count or start.
    """
    if split not in SPLITS:
        raise ArgumentError(f"unknown split '{split}'{nearest(str(split), list(SPLITS))} (known: {', '.join(SPLITS)})")
    for name, value in (("seed", seed), ("count", count), ("start", start)):
        _non_negative(name, value)
    return load_scenario(scenario).contexts(split, seed, count, start)


def dump_data(data: Any, path: str | Path) -> None:
    """Write JSON (``.json``) or YAML atomically (a reader never sees half a file), with the umask's mode."""
    path = Path(path)
    text = (json.dumps(data, indent=1) + "\n" if path.suffix.lower() == ".json"
            else yaml.safe_dump(data, sort_keys=False))
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
