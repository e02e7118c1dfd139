"""``{type: NAME, ...params}`` specs: a registry key plus that part's own validated parameters.

A part registered in a registry may carry a pydantic ``Config`` class; the declaration's other keys
are validated against it, and errors point at ``<where>.<param>`` in the source file.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from aehrl_core.errors import LocatedValueError, RegistryError
from aehrl_core.plugins import Registry


class PartSpec(BaseModel):
    """A plugin part chosen by ``type`` with free parameters checked later by the part itself."""

    model_config = ConfigDict(extra="allow", frozen=True, strict=True)
    type: str

    @property
    def params(self) -> dict[str, Any]:
        return dict(self.model_extra or {})


def resolve(declared: PartSpec, registry: Registry[Any], where: tuple[str | int, ...]) -> tuple[Any, BaseModel | None]:
    """``(part, validated params)``; raises :class:`LocatedValueError` at ``where`` on a bad type or param."""
    try:
        part = registry.get(declared.type)
    except RegistryError as exc:
        raise LocatedValueError(where + ("type",), str(exc)) from None
    config_cls = getattr(part, "Config", None)
    if config_cls is None:
        if declared.params:
            raise LocatedValueError(where + (next(iter(declared.params)),), f"'{declared.type}' takes no parameters")
        return part, None
    try:
        return part, config_cls.model_validate(declared.params)
    except ValidationError as exc:
        errors = exc.errors()
        err = errors[0]
        more = f" (and {len(errors) - 1} more error{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
        loc = tuple(err["loc"])
        inner = (err.get("ctx") or {}).get("error")
        if isinstance(inner, LocatedValueError):  # a cross-field rule of the part's Config names its key
            raise LocatedValueError(where + loc + inner.loc, str(inner) + more) from None
        if err["type"] == "extra_forbidden":
            expected = ", ".join(config_cls.model_fields) or "none"
            msg = f"unknown parameter of '{declared.type}' (expected one of: {expected})"
        else:
            msg = err["msg"].removeprefix("Value error, ") + (
                f" (got {err['input']!r})" if not isinstance(err.get("input"), (dict, list)) else "")
        raise LocatedValueError(where + loc, msg + more) from None
