"""Built-in encoders and intra-option policies (the AeHRL networks)."""

from __future__ import annotations

from aehrl_core import hookimpl


@hookimpl
def aehrl_register_encoders(registry) -> None:
    return None


@hookimpl
def aehrl_register_policies(registry) -> None:
    return None
