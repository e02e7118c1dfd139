"""The decoder gives the plans it gave before it was made fast, index for index.

``tests/data/decoder_fixture.json`` holds what the step-by-step decoder of commit c0198bd decoded
for fixed contexts from seed-0 policies: greedy, sampled with a seeded generator, and the choices of
``assign`` with augmentation and best-of-N. Regenerate it only for an intended change of the policy
(``tests/data/make_decoder_fixture.py``).
"""

from __future__ import annotations

import importlib.util
import json

import pytest

from helpers import ROOT

DATA = ROOT / "tests" / "data"
FIXTURE = json.loads((DATA / "decoder_fixture.json").read_text())


def _maker():
    found = importlib.util.spec_from_file_location("make_decoder_fixture", DATA / "make_decoder_fixture.py")
    module = importlib.util.module_from_spec(found)
    found.loader.exec_module(module)
    return module


@pytest.mark.parametrize("case", sorted(FIXTURE["cases"]))
def test_the_decoder_gives_the_fixtures_plans(case):
    expected = FIXTURE["cases"][case]
    maker = _maker()
    assert maker.SAMPLE_SEED == FIXTURE["sample_seed"] and maker.ASSIGN == FIXTURE["assign"]
    got = maker.decode_case(expected["hierarchy"], expected["scenario"], expected["contexts"])
    for mode in ("greedy", "sampled", "assign"):
        for field, plans in expected["plans"][mode].items():
            assert got[mode][field] == plans, (mode, field)


def test_the_fixture_is_not_trivial():
    """Seed-0 policies decode varied plans: a decoder that ignored its inputs would not match them."""
    for case in FIXTURE["cases"].values():
        for field, plans in case["plans"]["greedy"].items():
            assert len({v for plan in plans for v in plan}) > 1, field
        assert case["plans"]["greedy"] != case["plans"]["sampled"]
