"""Reading YAML/JSON documents and validating them with errors that point into the file.

``yaml.compose`` keeps every node's start mark, so a pydantic error ``loc`` such as
``("humans", 0, "skill")`` maps back to ``file.yaml:7:12 humans[0].skill``. JSON files are
parsed with :mod:`json` (so numbers mean what JSON says) and composed with PyYAML only for
positions. Nothing here executes data: ``yaml.safe_load`` semantics throughout.
"""

from __future__ import annotations

import difflib
import json
import re
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from aehrl_core.errors import ConfigError, LocatedValueError

M = TypeVar("M", bound=BaseModel)
Loc = tuple[str | int, ...]


@dataclass(frozen=True)
class Document:
    """Parsed data plus what is needed to point at a key in its source."""

    data: Any
    source: str
    node: yaml.Node | None = None

    def error(self, loc: Loc, message: str, cls: type[ConfigError] = ConfigError, *,
              at_key: bool = False) -> ConfigError:
        """A ``cls`` error positioned at ``loc`` (the nearest existing node when it is absent)."""
        line, column = position(self.node, loc, at_key=at_key)
        return cls(message, source=self.source, line=line, column=column, key=format_loc(loc) or None)


def format_loc(loc: Loc) -> str:
    """``("options", 2, "fields")`` -> ``options[2].fields``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def position(node: yaml.Node | None, loc: Loc, *, at_key: bool = False) -> tuple[int | None, int | None]:
    """1-based (line, column) of the value at ``loc``; of the deepest existing ancestor otherwise.

    With ``at_key`` the last mapping key's own position is given (an unknown key, say).
    """
    if node is None:
        return None, None
    mark = node.start_mark
    for n, part in enumerate(loc):
        if isinstance(node, yaml.MappingNode):
            hit = next(((k, v) for k, v in node.value if k.value == str(part)), None)
            if hit is None:
                break
            last = n == len(loc) - 1
            mark, node = (hit[0].start_mark if at_key and last else hit[1].start_mark), hit[1]
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and 0 <= part < len(node.value):
            node = node.value[part]
            mark = node.start_mark
        else:
            break
    return mark.line + 1, mark.column + 1


class _SafeLoaderNoDates(yaml.SafeLoader):
    """SafeLoader that keeps timestamps as strings (ids like 2024-01-01 stay text)."""


_SafeLoaderNoDates.add_constructor(
    "tag:yaml.org,2002:timestamp", _SafeLoaderNoDates.construct_yaml_str)
# YAML 1.1 (PyYAML) reads ``lr: 5e-4`` as the string "5e-4" (its floats need a dot); YAML 1.2 and
# JSON read a number. Accept exponent-only floats so a strict float field does not refuse them.
_SafeLoaderNoDates.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"), list("-+0123456789"))


def _check_duplicate_keys(node: yaml.Node, source: str, path: Loc = ()) -> None:
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, yaml.Node] = {}
        for key, value in node.value:
            name = key.value
            if name in seen:
                first = seen[name].start_mark.line + 1
                raise ConfigError(f"duplicate key (first at line {first})", source=source,
                                  line=key.start_mark.line + 1, column=key.start_mark.column + 1,
                                  key=format_loc(path + (name,)))
            seen[name] = key
            _check_duplicate_keys(value, source, path + (name,))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicate_keys(item, source, path + (i,))


class _DuplicateKey(Exception):
    def __init__(self, key: str) -> None:
        self.key = key


def _refuse_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``json.loads`` keeps the last of repeated keys silently; here, as in YAML files, a repeat is an error."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def parse_text(text: str, source: str, *, json_syntax: bool = False) -> Document:
    """Parse YAML (or JSON) text into a :class:`Document`; syntax errors become ConfigError."""
    if json_syntax:
        try:  # positions only; a JSON oddity PyYAML cannot read just loses them
            node = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            node = None
        try:
            data = json.loads(text, object_pairs_hook=_refuse_duplicates)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"invalid JSON: {exc.msg}", source=source, line=exc.lineno,
                              column=exc.colno) from None
        except _DuplicateKey as exc:
            if node is not None:
                _check_duplicate_keys(node, source)  # the same refusal, with the line and the key's path
            raise ConfigError(f"duplicate key '{exc.key}'", source=source) from None
        return Document(data, source, node)
    try:
        node = yaml.compose(text, Loader=_SafeLoaderNoDates)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"invalid YAML: {problem}", source=source,
                          line=mark.line + 1 if mark else None,
                          column=mark.column + 1 if mark else None) from None
    if node is None:
        return Document(None, source, None)
    _check_duplicate_keys(node, source)
    loader = _SafeLoaderNoDates("")
    try:
        data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ConfigError(f"invalid YAML: {exc}", source=source) from None
    finally:
        loader.dispose()
    return Document(data, source, node)


def read_document(path: str | Path) -> Document:
    """Read a YAML or JSON file (chosen by suffix) into a :class:`Document`."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("no such file", source=source) from None
    except IsADirectoryError:
        raise ConfigError("is a directory, expected a file", source=source) from None
    except UnicodeDecodeError:
        raise ConfigError("not a UTF-8 text file", source=source) from None
    except OSError as exc:  # permission denied, a name too long, ...
        raise ConfigError(f"cannot read it ({(exc.strerror or type(exc).__name__).lower()})", source=source) from None
    return parse_text(text, source, json_syntax=path.suffix.lower() == ".json")


def _model_at(model: type[BaseModel], loc: Loc) -> type[BaseModel] | None:
    """The pydantic model class that owns the key at ``loc`` (for key suggestions)."""
    current: Any = model
    for part in loc:
        current = _unwrap_model(current)
        if current is None:
            return None
        if isinstance(part, int):
            continue  # list items: the item model is found by _unwrap_model
        field = current.model_fields.get(part)
        if field is None:
            return None
        current = field.annotation
    return _unwrap_model(current)


def _unwrap_model(tp: Any) -> type[BaseModel] | None:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp
    for arg in typing.get_args(tp):
        found = _unwrap_model(arg)
        if found is not None:
            return found
    return None


def _describe(err: dict[str, Any], model: type[BaseModel] | None) -> tuple[Loc, str, bool]:
    """``(loc, message, point at the key rather than its value)`` of one pydantic error."""
    loc: Loc = tuple(p for p in err["loc"] if isinstance(p, int) or not str(p).startswith(("function-", "tagged-union")))
    kind = err["type"]
    ctx = err.get("ctx") or {}
    inner = ctx.get("error")
    if isinstance(inner, LocatedValueError):
        return loc + inner.loc, str(inner), False
    if kind == "extra_forbidden":
        owner = _model_at(model, loc[:-1]) if model is not None else None
        known = sorted(owner.model_fields) if owner else []
        near = difflib.get_close_matches(str(loc[-1]), known, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        return loc, (f"unknown key{hint} (expected one of: {', '.join(known)})" if known else "unknown key"), True
    if kind == "missing":
        return loc, "required key is missing", False
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    value = err.get("input")
    if not isinstance(value, (dict, list)):
        shown = repr(value)
        if len(shown) > 60:
            shown = shown[:57] + "..."
        msg = f"{msg} (got {shown})"
    return loc, msg, False


def located(exc: ValidationError, model: type[BaseModel] | None = None) -> LocatedValueError:
    """A validator's own validation of a part (``model``, when it is one) failed with ``exc``: its first error (an
    unknown key first, as a typo explains the key it misses) as the LocatedValueError that points the file's
    error into that part (``humans.max``)."""
    errors = sorted(exc.errors(), key=lambda err: err["type"] != "extra_forbidden")
    loc, msg, _ = _describe(errors[0], model)
    return LocatedValueError(loc, msg + _more(len(errors) - 1))


def _more(count: int) -> str:
    return f" (and {count} more error{'s' if count > 1 else ''})" if count else ""


def validate(model: type[M], doc: Document, *, context: dict[str, Any] | None = None) -> M:
    """Validate ``doc.data`` as ``model``; the first error becomes a positioned ConfigError."""
    if doc.data is None:
        raise ConfigError("empty document", source=doc.source)
    try:
        return model.model_validate(doc.data, context=context)
    except ValidationError as exc:
        errors = exc.errors()
        loc, msg, at_key = _describe(errors[0], model)
        raise doc.error(loc, msg + _more(len(errors) - 1), at_key=at_key) from None


def load(path: str | Path, model: type[M], *, context: dict[str, Any] | None = None) -> M:
    """Read and validate one file as ``model``."""
    return validate(model, read_document(path), context=context)


def document_from(obj: Any, source: str) -> Document:
    """Wrap in-memory data (a dict or an already-validated model) as a Document."""
    if isinstance(obj, BaseModel):
        obj = obj.model_dump(mode="python")
    return Document(obj, source, None)
