"""``aehrl plot pareto``: APS ± standard error against planning time, local search joined as a curve."""

from __future__ import annotations

import json
import math

import matplotlib
import pytest

matplotlib.use("Agg")

from helpers import assert_one_line_error, run_cli  # noqa: E402


def _row(label, ms, scores):
    mean = sum(scores) / len(scores)
    std = math.sqrt(sum((s - mean) ** 2 for s in scores) / (len(scores) - 1))
    return {"label": label, "summary": {"aps": mean, "aps_std": std, "ms_per_plan": ms, "bound_mean": 800.0},
            "per_context": {"expected": scores}}


REPORT = {"scenario": "setting_a", "contenders": [
    _row("local_search@2000", 800.0, [600.0, 640.0, 620.0, 660.0]),
    _row("AeHRL4", 3.0, [500.0, 540.0, 520.0, 560.0]),
    _row("local_search@250", 100.0, [550.0, 570.0, 560.0, 580.0]),
    _row("AeHRL4+aug8+polish1000", 400.0, [610.0, 650.0, 630.0, 670.0]),
]}


def test_points_are_means_with_standard_errors_and_search_is_one_curve_by_budget(tmp_path):
    from aehrl_core.pictures.comparison import pareto

    picture = pareto(REPORT, tmp_path / "p.png")
    points = {label: (ms, aps, se) for label, ms, aps, se in picture.data["points"]}
    # AeHRL4: mean 530, std sqrt((900 + 100 + 100 + 900) / 3) = 25.820, standard error 25.820 / 2 = 12.910
    assert points["AeHRL4"][:2] == (3.0, 530.0)
    assert math.isclose(points["AeHRL4"][2], 12.9099, rel_tol=1e-4)
    assert picture.data["search_curve"] == [(100.0, 565.0), (800.0, 630.0)]  # ordered by budget, not by input
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_draws_a_report_and_refuses_what_is_not_one(tmp_path):
    report = tmp_path / "r.json"
    report.write_text(json.dumps(REPORT))
    done = run_cli("plot", "pareto", report, "--out", tmp_path / "p.png")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "p.png").is_file()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"contenders": [{"label": "x"}]}))
    assert_one_line_error(run_cli("plot", "pareto", bad, "--out", tmp_path / "q.png"), str(bad), "not a report")
    assert_one_line_error(run_cli("plot", "pareto", tmp_path / "missing.json", "--out", tmp_path / "q.png"),
                          "missing.json", "cannot read")


def test_labels_of_two_contenders_at_the_same_place_do_not_overlap(tmp_path, monkeypatch):
    from pictures.test_plots import spy_on_figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from aehrl_core.pictures.comparison import pareto

    drawn = spy_on_figure(monkeypatch)
    twins = {"scenario": "setting_c", "contenders": [  # setting (c): the hybrid scores what local_search@1000 does
        _row("local_search@1000", 2445.0, [3170.0, 3180.0, 3190.0]),
        _row("AeHRL4+aug8+samples4+polish1000", 2600.0, [3165.0, 3175.0, 3185.0]),
        _row("local_search@8000", 20344.0, [3330.0, 3340.0, 3350.0]),
        _row("greedy", 172.0, [2870.0, 2880.0, 2890.0])]}
    pareto(twins, tmp_path / "p.png")
    ax = drawn["figure"].axes[0]
    renderer = FigureCanvasAgg(drawn["figure"]).get_renderer()
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts]
    assert len(boxes) == 4
    for n, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[n + 1:]:
            assert not box_a.overlaps(box_b), (a, b)


def test_compare_draws_the_pareto_of_pooled_reports_a_models_seeds_one_point_with_their_standard_error(tmp_path,
                                                                                                       monkeypatch):
    from evaluate.test_seed_stats import _per_seed, _reports

    from aehrl_core.evaluate import compare as compare_module

    drawn = []
    real = compare_module.pareto
    monkeypatch.setattr(compare_module, "pareto", lambda report, path, **kw: drawn.append(real(report, path, **kw)))
    sweep = _reports(tmp_path)  # one report per training seed, as aehrl sweep writes them, RA in its own
    files = compare_module.compare(sweep, tmp_path / "out")["setting_a"]["files"]
    assert files[-1] == str(tmp_path / "out" / "pareto.png")
    assert (tmp_path / "out" / "pareto.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    points = {label: (aps, se) for label, _ms, aps, se in drawn[0].data["points"]}
    assert sorted(points) == ["AeHRL4", "AtRL", "HRL4", "RA"]
    # AeHRL4's seeds average 420, 421 and 419 over the contexts: the mean 420, std 1, standard error 1 / sqrt(3)
    assert [sum(s) / len(s) for s in _per_seed("AeHRL4")] == [420.0, 421.0, 419.0]
    assert points["AeHRL4"] == pytest.approx((420.0, 1 / math.sqrt(3)))
    # one seed (the baseline): the standard error over its contexts, as in one report
    assert points["RA"][1] == pytest.approx(math.sqrt(sum((v - 25.0) ** 2 for v in (10, 20, 30, 40)) / 3) / 2)
