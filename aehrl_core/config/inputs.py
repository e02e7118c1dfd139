"""Contexts and plans as the Python API takes them: a path, a dict or a model, validated with file:line errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from aehrl_core.config.loader import Document, document_from, read_document, validate
from aehrl_core.config.scenario import load_scenario
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import IndexedPlan, Plan
from aehrl_core.domain.scenario import ScenarioLike
from aehrl_core.errors import ConfigError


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
