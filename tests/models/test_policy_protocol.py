"""The intra-option policy contract (aehrl_core/models/policies/protocol.py): what a policy declares is read in one
place, what it leaves out keeps its default, and every capability is documented in docs/hooks.md."""

from __future__ import annotations

import dataclasses

import pytest
from torch import nn

from aehrl_core.models.policies.gru import GRUPolicy
from aehrl_core.models.policies.nar import NARPolicy
from aehrl_core.models.policies.protocol import Capabilities, ProposingPolicy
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


def test_a_policy_that_says_it_proposes_has_the_method_or_its_hierarchy_is_refused_when_built(setting_a):
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.errors import ConfigError
    from aehrl_core.models.hierarchy import build_policy
    from aehrl_core.plugins import Plugins, build_plugin_manager
    from helpers import WP_SMALL

    class Forgetful(nn.Module):  # NAR's decoding, and the capabilities, but no proposal()
        Config = NARPolicy.Config
        reads_reference, reads_plan, proposes = True, False, True

        def __init__(self, d, fields, config=None):
            super().__init__()
            self.inner, self.fields = NARPolicy(d, fields, config), list(fields)

        def forward(self, *args, **kwargs):
            return self.inner(*args, **kwargs)

    assert isinstance(NARPolicy(8, []), ProposingPolicy) and not isinstance(Forgetful(8, []), ProposingPolicy)
    plugins = Plugins(build_plugin_manager())
    plugins.policies.add("forgetful", Forgetful)
    options = [{**WP_SMALL["options"][0], "policy": {"type": "forgetful"}}]
    config = load_hierarchy({**WP_SMALL, "options": options}, plugins=plugins)
    with pytest.raises(ConfigError, match=r"^options\[0\]\.policy\.type: policy 'forgetful' declares `proposes` but "
                                          r"has no proposal\(c, c_w, reference\) .*WP1-small cannot be built$"):
        build_policy(config, setting_a, plugins, seed=0)
    assert build_policy(load_hierarchy(WP_SMALL, plugins=plugins), setting_a, plugins, seed=0).proposes
