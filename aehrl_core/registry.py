"""Registries: named parts of one kind, each remembered with the plugin that added it.

A registry hook (``aehrl_core/hookspecs.py``) receives one and fills it; :class:`~aehrl_core.plugins.Plugins`
keeps one per kind. An unknown name suggests the nearest known one.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator
from typing import Generic, TypeVar

from aehrl_core.errors import RegistryError

T = TypeVar("T")


def nearest(name: str, known: list[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest known name, or an empty string."""
    hit = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    return f"; did you mean '{hit[0]}'?" if hit else ""


class Registry(Generic[T]):
    """Named parts of one kind, each remembered with the plugin that added it."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._items: dict[str, T] = {}
        self._owners: dict[str, str] = {}

    def add(self, name: str, item: T, *, plugin: str = "<direct>") -> None:
        """Register ``item`` under ``name``; a second plugin using the same name is an error."""
        if not isinstance(name, str) or not name:
            raise RegistryError(f"{plugin}: {self.kind} key must be a non-empty string, got {name!r}")
        if name in self._items:
            raise RegistryError(
                f"{self.kind} '{name}' is registered twice: by plugin '{self._owners[name]}' and by plugin '{plugin}'")
        self._items[name] = item
        self._owners[name] = plugin

    def get(self, name: str) -> T:
        """The part called ``name``; an unknown name lists the known ones and the nearest."""
        try:
            return self._items[name]
        except KeyError:
            known = sorted(self._items)
            raise RegistryError(
                f"unknown {self.kind[:-1].replace('_', ' ')} '{name}'{nearest(name, known)} "
                f"(known: {', '.join(known) or 'none'})") from None

    def problem(self, name: str) -> str | None:
        """The error message :meth:`get` would raise for ``name``, or None when it is known."""
        try:
            self.get(name)
        except RegistryError as exc:
            return str(exc)
        return None

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def names(self) -> list[str]:
        return list(self._items)

    def owner(self, name: str) -> str:
        return self._owners[name]

    def items(self) -> Iterator[tuple[str, T]]:
        return iter(self._items.items())
