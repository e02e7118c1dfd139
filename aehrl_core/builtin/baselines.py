"""Built-in baselines that need nothing but a scenario's decision fields."""

from __future__ import annotations

from aehrl_core.markers import hookimpl
from aehrl_core.baselines.random import random_plan


@hookimpl
def aehrl_register_baselines(registry) -> None:
    registry.add("random", random_plan)
