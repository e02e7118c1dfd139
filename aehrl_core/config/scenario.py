"""Scenario files: ``type:`` picks the scenario plugin, whose config model validates the rest."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from aehrl_core.config.bundled import known_names, search_folders
from aehrl_core.config.loader import Document, read_document, validate
from aehrl_core.domain.scenario import Scenario, ScenarioConfig, ScenarioLike
from aehrl_core.errors import ConfigError, RegistryError
from aehrl_core.plugins import Plugins, default_plugins

DEFAULT_SCENARIO_TYPE = "surveillance"


def scenario_type_of(doc: Document, plugins: Plugins) -> Any:
    """The registered scenario class named by the document's ``type`` key."""
    if not isinstance(doc.data, dict):
        raise doc.error((), "a scenario file must be a mapping")
    if "type" not in doc.data:
        raise doc.error(("type",), f"required key is missing (one of: {', '.join(plugins.scenarios.names())})")
    try:
        return plugins.scenarios.get(str(doc.data["type"]))
    except RegistryError as exc:
        raise doc.error(("type",), str(exc)) from None


def load_scenario_config(doc_or_path: Document | str | Path, plugins: Plugins) -> ScenarioConfig:
    doc = doc_or_path if isinstance(doc_or_path, Document) else read_document(doc_or_path)
    cls = scenario_type_of(doc, plugins)
    config = validate(cls.Config, doc, context={"plugins": plugins})
    if not isinstance(config, ScenarioConfig):
        raise ConfigError(f"scenario plugin '{config.type}': Config must subclass ScenarioConfig", source=doc.source)
    return config


def scenario_path(name: str | Path) -> Path:
    """A scenario file from a path or a name (``setting_a``, ``a``) under ``./scenarios`` or the project's."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml", ".json") or path.exists():
        return path
    for folder in search_folders("scenarios"):
        for stem in (str(name), f"setting_{name}"):
            candidate = folder / f"{stem}.yaml"
            if candidate.exists():
                return candidate
    known = known_names("scenarios")
    raise ConfigError(f"no scenario file or known scenario named '{name}' (known: {', '.join(known) or 'none'})",
                      source=str(name))


def rebuild_scenario(saved: Mapping[str, Any], plugins: Plugins) -> Scenario:
    """The scenario a saved config describes (a checkpoint's ``model.yaml``, a report, a sweep cell, the
    config a worker process is started with): its ``type`` picks the registered class."""
    cls = plugins.scenarios.get(saved["type"])
    return cls.from_config(cls.Config.model_validate(saved), plugins)


def load_scenario(given: ScenarioLike = None, *, plugins: Plugins | None = None) -> Scenario:
    """A configured scenario object from a file, a name, a config, or the default (``None``)."""
    plugins = plugins or default_plugins()
    if isinstance(given, Scenario):
        return given
    if given is None:
        cls = plugins.scenarios.get(DEFAULT_SCENARIO_TYPE)
        config = cls.Config()
    elif isinstance(given, ScenarioConfig):
        cls, config = plugins.scenarios.get(given.type), given
    else:
        config = load_scenario_config(scenario_path(given), plugins)
        cls = plugins.scenarios.get(config.type)
    return cls.from_config(config, plugins)
