"""aehrl_core/planning/decoding.py: one decoding recipe, read from and printed to a contender's name."""

from __future__ import annotations

import pytest

from aehrl_core.errors import ArgumentError
from aehrl_core.planning.decoding import ContenderName, Decoding

RECIPES = [Decoding(), Decoding(augment=8), Decoding(samples=4, polish=1000), Decoding(passes=3, samples=16),
           Decoding(augment=9, samples=2, polish=30, passes=2), Decoding(search=200),
           Decoding(augment=3, symmetries=False)]


@pytest.mark.parametrize("decoding", RECIPES, ids=str)
def test_a_decoding_prints_to_the_name_it_is_read_from(decoding):
    assert Decoding.parse(str(decoding)) == decoding
    assert ContenderName.parse(f"runs/wp1{decoding}") == ContenderName("runs/wp1", decoding)
    assert Decoding.from_fields(decoding.fields()) == decoding


def test_settings_come_in_any_order_and_print_in_one():
    given = Decoding.parse("+polish50+samples4+aug16")
    assert given == Decoding(augment=16, samples=4, polish=50)
    assert str(given) == "+aug16+samples4+polish50" and given.key == str(given)
    assert str(Decoding()) == "" and Decoding.parse("") == Decoding()


def test_a_report_row_without_a_setting_has_its_default():
    assert Decoding.from_fields({"label": "AeHRL4", "samples": 4}) == Decoding(samples=4)


def test_a_baseline_name_carries_its_budget():
    assert ContenderName.parse("local_search@8000") == ContenderName("local_search", Decoding(), 8000)
    assert ContenderName.parse("greedy") == ContenderName("greedy")
    assert str(ContenderName("local_search", budget=200)) == "local_search@200"
    for bad in ("local_search@0", "local_search@many"):
        with pytest.raises(ArgumentError, match="the budget after @ must be a whole number"):
            ContenderName.parse(bad)


@pytest.mark.parametrize(("settings", "message"), [
    ({"augment": 0}, "augment must be at least 1, got 0"),
    ({"samples": 0}, "samples must be at least 1, got 0"),
    ({"polish": -1}, "polish must be a non-negative integer, got -1"),
    ({"passes": 0}, "passes must be at least 1, got 0"),
    ({"augment": True}, "augment must be at least 1, got True"),
    ({"symmetries": 0}, "symmetries must be True or False, got 0"),
    ({"search": 20, "samples": 4}, "search@CALLS plans on its own"),
])
def test_a_bad_recipe_is_refused_in_one_line(settings, message):
    with pytest.raises(ArgumentError, match=message) as info:
        Decoding(**settings)
    assert "\n" not in str(info.value)


def test_a_decoding_is_frozen():
    with pytest.raises(AttributeError):
        Decoding().samples = 4  # type: ignore[misc]
