"""A test plugin: the ``gated`` trainer, PPO that stops before one iteration until a test opens its gate.

Kill-and-resume tests put this folder on ``PYTHONPATH`` (the ``aehrl`` entry point is in the
``.dist-info`` beside it), set ``AEHRL_TEST_GATE`` to a folder and wait for ``reached`` there instead
of racing a sleep: the run has then finished and checkpointed exactly ``gate_at`` iterations (a
multiple of ``validate_every``), and stays there until ``open`` exists in the same folder. Without
the variable the trainer is plain PPO. Not part of the package.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from pydantic import Field

from aehrl_core import hookimpl
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.trainer import PPOTrainer

GATE_ENV = "AEHRL_TEST_GATE"


class GatedConfig(PPOConfig):
    gate_at: int | None = Field(None, ge=0)  #: iterations finished when the run stops at the gate


class GatedTrainer(PPOTrainer):
    Config = GatedConfig

    def iteration(self) -> dict[str, float]:
        folder = os.environ.get(GATE_ENV)
        if folder and self.iterations_done == self.config.gate_at:
            gate = Path(folder)
            (gate / "reached").touch()
            while not (gate / "open").exists():
                time.sleep(0.05)
        return super().iteration()


@hookimpl
def aehrl_register_trainers(registry) -> None:
    registry.add("gated", GatedTrainer)
