"""The intra-option policy contract (aehrl_core/models/policies/protocol.py): what a policy declares is read in one
place, what it leaves out keeps its default, and every capability is documented in docs/hooks.md."""

from __future__ import annotations

import dataclasses

from aehrl_core.models.policies.gru import GRUPolicy
from aehrl_core.models.policies.nar import NARPolicy
from aehrl_core.models.policies.protocol import Capabilities
from helpers import ROOT


def test_a_policy_that_declares_nothing_has_the_defaults():
    class Plain:  # a plugin's policy written before any capability existed
        pass

    assert Capabilities.of(Plain) == Capabilities() == Capabilities(reads_reference=False, reads_plan=True,
                                                                    shares_repeats=False, mixed_greedy=False)


def test_the_built_in_policies_declare_what_they_do():
    gru, nar = Capabilities.of(GRUPolicy), Capabilities.of(NARPolicy)
    assert (gru.reads_reference, gru.reads_plan, gru.shares_repeats, gru.mixed_greedy) == (False, True, False, True)
    assert (nar.reads_reference, nar.reads_plan, nar.shares_repeats, nar.mixed_greedy) == (True, False, True, True)


def test_every_capability_is_documented_in_hooks_md():
    docs = (ROOT / "docs" / "hooks.md").read_text()
    for field in dataclasses.fields(Capabilities):
        assert f"| `{field.name}` |" in docs, f"capability {field.name} is not in docs/hooks.md's table"
