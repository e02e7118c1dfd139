"""aehrl: attention-enhanced hierarchical RL for the initial task assignment of MH-MR teams."""

from __future__ import annotations

import os

# OpenMP threads that sleep instead of spinning while they wait: beside one other core-bound process
# a 2-thread training iteration then takes 1.6x its quiet time instead of 12x (benchmarks/train.py
# --busy, docs/training.md). Set before torch is imported; a user's own setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from aehrl_core.api import (  # noqa: E402
    baseline,
    dump_data,
    generate,
    load_context,
    load_plan,
    load_scenario,
    simulate,
)
from aehrl_core.errors import AehrlError, ConfigError, PlanError  # noqa: E402
from aehrl_core.markers import hookimpl  # noqa: E402
from aehrl_core.planning.decoding import Decoding  # noqa: E402
from aehrl_core.plugins import Plugins, build_plugin_manager  # noqa: E402
from aehrl_core.version import __version__  # noqa: E402


def load_policy(path, *, scenario=None, tracking_uri=None):
    """A trained policy from ``aehrl train``'s output directory or MLflow (``runs:/<id>/model``):
    ``load_policy(d).assign(context)``."""
    from aehrl_core.planning.assign import load_policy as _load  # defers torch: import aehrl_core stays light

    return _load(path, scenario=scenario, tracking_uri=tracking_uri)


def train_model(hierarchy=None, scenario="setting_a", **kwargs):
    """Train a hierarchy (see :func:`aehrl_core.train.run.train`); returns a TrainResult."""
    from aehrl_core.train.run import train as _train  # defers torch: import aehrl_core stays light

    return _train(hierarchy, scenario, **kwargs)

__all__ = ["AehrlError", "ConfigError", "Decoding", "PlanError", "__version__", "baseline", "dump_data",
           "generate", "hookimpl", "load_context", "load_plan", "load_policy", "load_scenario", "simulate",
           "train_model"]


def _register_envs() -> None:
    """Register the installed plugins' gymnasium environments, so ``gymnasium.make("aehrl/...")`` works after
    ``import aehrl_core`` (gymnasium 1.x has no entry-point loader; ale-py and highway-env do the same).

    A plugin manager of its own, not :func:`~aehrl_core.plugins.default_plugins`: the block list is still read
    on first use. The hooks only name entry points (``"pkg.env:Class"``), so no environment, simulator or torch
    is imported here. Nothing a plugin does may break the import: a broken plugin (a failed import, a
    misspelt hook) is reported, with its fix, by the same code when the plugins are first used.
    """
    try:
        Plugins(build_plugin_manager()).register_envs()
    except Exception:  # noqa: BLE001 - raised again, with context, on first use
        pass


_register_envs()
