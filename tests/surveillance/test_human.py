"""The human performance model pinned to docs/model.md §4.4 by value."""

import math

import pytest

from aehrl_core.domain.context import Human
from aehrl_surveillance.human import PaperHumanModel, busy_in_window, complexity, fatigue, workload


def test_workload_is_one_in_the_ideal_band():
    assert workload(0.5) == 1.0
    assert workload(0.45) == 1.0
    assert workload(0.0) == 0.5
    assert workload(0.3) == pytest.approx(-2.47 * 0.09 + 2.22 * 0.3 + 0.5)
    assert workload(0.65) == pytest.approx(-4.08 * 0.65**2 + 5.31 * 0.65 - 0.724)
    assert workload(1.0) == pytest.approx(-4.08 + 5.31 - 0.724)


def test_fatigue_starts_after_one_hour_and_floors_at_four():
    assert fatigue(0.0) == fatigue(0.999) == 1.0
    assert fatigue(1.0) == pytest.approx(1.0)
    assert fatigue(2.0) == pytest.approx(0.7)
    assert fatigue(4.0) == pytest.approx(0.1)
    assert fatigue(9.0) == 0.1


def test_complexity_sigmoid():
    assert complexity(95) == pytest.approx(0.9677, abs=1e-4)
    assert complexity(180) == 0.5
    assert complexity(245) == pytest.approx(1 / (1 + math.exp(0.04 * 65)))


def test_busy_window_counts_only_the_last_300_seconds():
    starts, ends = [0.0, 100.0, 500.0], [50.0, 400.0, 520.0]
    assert busy_in_window(starts, ends, 520.0) == pytest.approx((400 - 220) + 20)
    assert busy_in_window([0.0], [50.0], 50.0) == pytest.approx(50.0)  # the caller divides by 300, not by 50
    assert busy_in_window([], [], 10.0) == 0.0


def test_probability_is_capped_at_one_and_fast_path_agrees():
    # by hand: sin(0.785)^2 = 0.499602, E_w(0.6507) = -4.08 u^2 + 5.31 u - 0.724 = 1.003702,
    # F_s(15) = 1 / (1 + e^-6.6) = 0.998641, so uncapped P = 0.5 + 0.500770 = 1.000770 > 1
    expert = Human(id="H1", cognitive=0.785, skill=0.785)
    model = PaperHumanModel()
    assert model.probability(expert, start=300.0, utilisation=0.6507, working_s=300.0, t_bar=15.0) == 1.0
    fast = model.for_humans([expert])
    # busy over [104.79, 300] of the window [0, 300]: u = 195.21 / 300 = 0.6507
    assert fast(0, 300.0, [104.79], [300.0], 195.21, 15.0) == 1.0
    # just below the cap both paths give the uncapped value: u = 0.3 -> E_w = 0.9437, P = 0.970834
    assert model.probability(expert, start=90.0, utilisation=0.3, working_s=90.0, t_bar=15.0) == pytest.approx(
        0.970834, abs=1e-6)
    assert fast(0, 90.0, [0.0], [90.0], 90.0, 15.0) == pytest.approx(0.970834, abs=1e-6)


def test_busy_clock_counts_busy_time_not_time_on_shift():
    h = Human(id="H1", cognitive=0.5, skill=0.5)
    shift = PaperHumanModel().for_humans([h])
    busy = PaperHumanModel(PaperHumanModel.Config(fatigue_clock="busy")).for_humans([h])
    # 2 h on shift, 10 min of work so far: only the shift clock is tired
    args = (0, 7200.0, [7100.0], [7200.0], 600.0, 95.0)
    u = 100 / 300
    base = math.sin(0.5) * workload(u) * math.sin(0.5) * complexity(95.0)
    assert shift(*args) == pytest.approx(0.5 + fatigue(2.0) * base)
    assert busy(*args) == pytest.approx(0.5 + base)
