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

__all__ = ["AehrlError", "ConfigError", "PlanError", "__version__", "baseline", "dump_data", "generate",
           "hookimpl", "load_context", "load_plan", "load_scenario", "simulate"]
