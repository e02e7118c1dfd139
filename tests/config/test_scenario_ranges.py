"""Team-size ranges in scenario files (docs/model.md §2.2): ``{min: N, max: M}`` where a count may be drawn, and
every broken range reported at ``file:line:col key`` with the reason, through ``aehrl validate`` and through
``load_scenario``."""

from __future__ import annotations

import pytest

import aehrl_core as ae
from aehrl_core.errors import ConfigError
from helpers import ROOT, validate_reports_each

BROKEN = ROOT / "tests" / "data" / "scenarios"

#: file -> (line, column, key, fragments of the message)
CASES = {
    "range_reversed.yaml": (6, 8, "humans.max", ["must be greater than min (20)"]),
    "range_empty.yaml": (5, 23, "robots.max", ["must be greater than min (7)", "a fixed count is a number"]),
    "range_below_one.yaml": (5, 15, "robots.min", ["greater than or equal to 1", "(got 0)"]),
    "range_as_list.yaml": (6, 8, "tasks", ["a count is a number or a range {min: N, max: M}"]),
    "range_over_limit.yaml": (4, 23, "tasks.max", ["must be at most 10000 (got 20000)"]),
    "range_unknown_key.yaml": (4, 22, "humans.mx", ["did you mean 'max'?", "(expected one of: max, min)"]),
    "range_not_integer.yaml": (5, 23, "robots.max", ["valid integer", "(got 24.5)"]),
    "range_for_deadline.yaml": (5, 13, "deadline_s", ["valid number"]),
}


def test_every_broken_file_has_a_case():
    assert sorted(p.name for p in BROKEN.glob("*.yaml")) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_broken_range_raises_a_positioned_config_error(name):
    line, column, key, fragments = CASES[name]
    path = BROKEN / name
    with pytest.raises(ConfigError) as info:
        ae.load_scenario(path)
    err = info.value
    assert (err.source, err.line, err.column, err.key) == (str(path), line, column, key)
    assert str(err).startswith(f"{path}:{line}:{column} {key}: ")
    assert all(fragment in err.message for fragment in fragments), err.message


def test_the_cli_reports_every_broken_file_in_its_own_line():
    proc = validate_reports_each("tests/data/scenarios", CASES, "scenarios/setting_mix.yaml")
    assert proc.stdout.startswith("ok  scenarios/setting_mix.yaml")


def test_a_range_and_a_count_mix_in_one_file(tmp_path):
    path = tmp_path / "part.yaml"
    path.write_text("type: surveillance\nname: part\nhumans: 5\nrobots: {min: 2, max: 4}\ntasks: 30\n")
    config = ae.load_scenario(path).config
    assert (config.humans, config.robots.min, config.robots.max, config.tasks) == (5, 2, 4, 30)
