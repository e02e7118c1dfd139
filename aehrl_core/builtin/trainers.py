"""Built-in training algorithms."""

from __future__ import annotations

from aehrl_core import hookimpl


@hookimpl
def aehrl_register_trainers(registry) -> None:
    return None
