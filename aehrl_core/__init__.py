"""aehrl: attention-enhanced hierarchical RL for the initial task assignment of MH-MR teams."""

from __future__ import annotations

import pluggy

__version__ = "0.1.0"

#: marker for plugin hook implementations: ``@hookimpl def aehrl_register_encoders(registry): ...``
hookimpl = pluggy.HookimplMarker("aehrl")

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


def load_policy(path, *, scenario=None):
    """A trained policy from ``aehrl train``'s output directory: ``load_policy(d).assign(context)``."""
    from aehrl_core.assign import load_policy as _load

    return _load(path, scenario=scenario)


def train_model(hierarchy=None, scenario="setting_a", **kwargs):
    """Train a hierarchy (see :func:`aehrl_core.train.run.train`); returns a TrainResult."""
    from aehrl_core.train.run import train as _train

    return _train(hierarchy, scenario, **kwargs)

__all__ = ["AehrlError", "ConfigError", "PlanError", "__version__", "baseline", "dump_data", "generate",
           "hookimpl", "load_context", "load_plan", "load_policy", "load_scenario", "simulate", "train_model"]
