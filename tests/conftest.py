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
