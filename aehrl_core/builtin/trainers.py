"""Built-in training algorithms."""

from __future__ import annotations

from aehrl_core.markers import hookimpl


@hookimpl
def aehrl_register_trainers(registry) -> None:
    from aehrl_core.train.trainer import PPOTrainer  # defers torch: most plugin managers never train

    registry.add("ppo", PPOTrainer)
