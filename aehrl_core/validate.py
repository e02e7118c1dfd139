"""``aehrl validate``: recognise which of our formats a file is, and check it fully."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.config.inputs import load_context, load_plan
from aehrl_core.config.loader import Document, read_document, validate
from aehrl_core.config.scenario import load_scenario_config
from aehrl_core.config.sweep import load_sweep
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.domain.scenario import ScenarioLike
from aehrl_core.plugins import default_plugins

#: kind -> (does this document look like it?, check it) in the order they are tried
Checker = Callable[[Document, Any, Any], None]


def _check_scenario(doc: Document, scenario: Any, context: Any) -> None:
    load_scenario_config(doc, default_plugins())


def _check_context(doc: Document, scenario: Any, context: Any) -> None:
    load_context(doc, scenario=scenario)


def _check_plan(doc: Document, scenario: Any, context: Context | None) -> None:
    if context is None:
        validate(Plan, doc)
    else:
        load_plan(doc, context, scenario=scenario)


def _check_hierarchy(doc: Document, scenario: Any, context: Any) -> None:
    load_hierarchy(doc)


def _check_sweep(doc: Document, scenario: Any, context: Any) -> None:
    load_sweep(doc)


def _keys(doc: Document) -> set[str]:
    return set(doc.data) if isinstance(doc.data, dict) else set()


KINDS: dict[str, tuple[Callable[[Document], bool], Checker]] = {
    "plan": (lambda d: "assignments" in _keys(d), _check_plan),
    "hierarchy": (lambda d: "options" in _keys(d), _check_hierarchy),
    "sweep": (lambda d: "grid" in _keys(d), _check_sweep),
    "scenario": (lambda d: "type" in _keys(d), _check_scenario),
    "context": (lambda d: bool({"humans", "robots", "tasks"} & _keys(d)), _check_context),
}


def detect(doc: Document) -> str | None:
    return next((kind for kind, (looks, _) in KINDS.items() if looks(doc)), None)


def validate_file(path: str | Path, *, scenario: ScenarioLike = None, context: Context | None = None) -> str:
    """Validate one file; returns its kind, raises a positioned ConfigError when it is bad."""
    doc = read_document(path)
    kind = detect(doc)
    if kind is None:
        raise doc.error((), f"not a file aehrl knows (expected one of: {', '.join(KINDS)}; "
                            "recognised by their top-level keys)")
    KINDS[kind][1](doc, scenario, context)
    return kind
