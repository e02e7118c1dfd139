"""Fixtures of the network tests: the plugins, small batches of settings a and c, a policy builder.

Every test here runs torch on one intra-op thread: the networks are small, the batches tiny, and
two threads on a shared two-core machine spend more time waiting for each other than computing.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import ROOT

HIERARCHIES = ROOT / "hierarchies"


@pytest.fixture(autouse=True, scope="module")
def _one_thread(one_torch_thread):
    yield


@pytest.fixture(scope="session")
def plugins():
    from aehrl_core.plugins import default_plugins

    return default_plugins()


@pytest.fixture(scope="session")
def setting_c():
    import aehrl_core as ae

    return ae.load_scenario("setting_c")


@pytest.fixture(scope="session")
def contexts_a(setting_a):
    """Three evaluation contexts of setting a (5 humans, 7 robots, 50 POIs)."""
    return [setting_a.context("evaluation", 0, n) for n in range(3)]


@pytest.fixture(scope="session")
def batch_a(setting_a, contexts_a):
    from aehrl_core.models.batch import ContextBatch

    return ContextBatch.from_contexts(setting_a, contexts_a)


@pytest.fixture(scope="session")
def build(setting_a, plugins):
    """``build("aehrl4")`` or ``build({...hierarchy data...})``: a fresh policy, seed 0 unless given."""
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.models.hierarchy import build_policy

    def make(hierarchy: str | Path | dict, *, seed: int = 0, scenario=None):
        source = HIERARCHIES / f"{hierarchy}.yaml" if isinstance(hierarchy, str) else hierarchy
        config = load_hierarchy(source, plugins=plugins)
        return build_policy(config, scenario or setting_a, plugins, seed=seed)

    return make
