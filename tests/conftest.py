"""Shared fixtures: the installed plugins, the settings, the worked examples."""

from __future__ import annotations

import json

import pytest

from helpers import EXAMPLES


@pytest.fixture(scope="session")
def setting_a():
    import aehrl_core as ae

    return ae.load_scenario("setting_a")


@pytest.fixture(scope="session")
def examples() -> dict[str, dict]:
    return {e["stem"]: e for e in json.loads((EXAMPLES / "expected.json").read_text())}


@pytest.fixture(scope="module")
def one_torch_thread():
    """torch on one intra-op thread for a module: small networks and tiny batches on a shared two-core
    machine, where two threads spend more time waiting for each other than computing."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)
