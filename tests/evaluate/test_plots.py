"""Pictures: each one is a readable PNG and its data is what SPEC 4 / 7 say it should show."""

from __future__ import annotations


import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.errors import AehrlError
from aehrl_core.evaluate import plots
from aehrl_core.evaluate.compare import comparison_rows
from helpers import EXAMPLES, assert_one_line_error, run_cli, run_main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
QUEUE = EXAMPLES / "02-queue-for-one-operator"
TINY = {"batch_contexts": 2, "samples_per_context": 2, "minibatch": 4, "epochs": 1, "validation_contexts": 2,
        "validate_every": 1, "workers": 0, "threads": 1}


def assert_png(path) -> None:
    import matplotlib.image

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    pixels = matplotlib.image.imread(path)
    assert pixels.ndim == 3 and pixels.shape[0] > 50 and pixels.shape[1] > 50


@pytest.fixture(scope="module")
def queue():
    context = ae.load_context(f"{QUEUE}.context.json")
    return context, ae.simulate(context, f"{QUEUE}.plan.json")


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    """Tiny AeHRL4 (attention everywhere) and HRL4 (no attention) checkpoints: one PPO iteration each."""
    root = tmp_path_factory.mktemp("checkpoints")
    return {name: ae.train_model(name, "setting_a", iterations=1, out=root / name, tracking=False, progress=False,
                                 overrides=TINY).out for name in ("aehrl4", "hrl4")}


# --------------------------------------------------------------------------- timeline


def test_timeline_has_a_lane_per_robot_then_per_human(queue, tmp_path):
    context, result = queue
    picture = plots.timeline(context, result, tmp_path / "timeline.png")
    assert picture.path == tmp_path / "timeline.png"
    assert_png(picture.path)
    assert picture.data["lanes"] == ["R1", "R2", "H1", "H2"]
    assert {bar[0] for bar in picture.data["bars"]} == set(picture.data["lanes"])


def test_timeline_human_bars_are_the_busy_intervals_plus_idle_gaps(queue, tmp_path):
    context, result = queue
    bars = plots.timeline(context, result, tmp_path / "t.png").data["bars"]
    for human, intervals in result.humans.items():
        busy = [(s, e, a) for lane, s, e, a, _ in bars if lane == human and a != "idle"]
        assert busy == [(iv.start, iv.end, iv.activity) for iv in intervals]
        lane = sorted((s, e) for ln, s, e, _, _ in bars if ln == human)
        assert lane[0][0] == 0.0 and lane[-1][1] == pytest.approx(result.makespan)
        assert all(a[1] == pytest.approx(b[0]) for a, b in zip(lane, lane[1:]))  # no gap, no overlap


def test_timeline_classification_bars_read_p_and_points(queue, tmp_path):
    context, result = queue
    bars = plots.timeline(context, result, tmp_path / "t.png").data["bars"]
    labels = {label for lane, _, _, activity, label in bars if activity == "classify"}
    assert labels == {"T1 .70/35", "T3 .82/25"}  # P(T1) = 0.7011, P(T3) = 0.8191


def test_timeline_robot_lanes_follow_the_task_records(queue, tmp_path):
    context, result = queue
    bars = plots.timeline(context, result, tmp_path / "t.png").data["bars"]
    r2 = [(s, e, a) for lane, s, e, a, _ in bars if lane == "R2"]
    t2, t3 = result.tasks["T2"], result.tasks["T3"]
    # R2 waits for H1 (busy co-driving R1) until 125 s, then is co-driven to T2
    assert r2[0] == (0.0, 125.0, "wait")
    assert r2[1] == (125.0, t2.arrive, "travel")
    assert r2[2] == (t2.arrive, t2.capture_end, "capture")
    assert r2[3] == (t2.capture_end, t3.arrive, "travel")
    assert r2[5] == (t3.capture_end, result.robots["R2"], "return")
    assert r2[-1][2] == "idle" and r2[-1][1] == pytest.approx(result.makespan)


# --------------------------------------------------------------------------- map


def test_mission_map_routes_and_classifiers(queue, tmp_path):
    context, result = queue
    picture = plots.mission_map(context, result, tmp_path / "map.png")
    assert_png(picture.path)
    assert picture.data["routes"] == {"R1": ["T1"], "R2": ["T2", "T3"]}
    assert picture.data["classified_by"] == {"T1": "H2", "T2": "onboard", "T3": "H2"}


def test_mission_map_of_a_setting_a_plan_visits_every_task_once(tmp_path):
    stem = EXAMPLES / "03-setting-a-random-plan"
    context = ae.load_context(f"{stem}.context.json")
    result = ae.simulate(context, f"{stem}.plan.json")
    data = plots.mission_map(context, result, tmp_path / "map.png").data
    assert set(data["routes"]) == {r.id for r in context.robots}
    visited = [t for route in data["routes"].values() for t in route]
    assert sorted(visited) == sorted(t.id for t in context.tasks)
    for robot, route in data["routes"].items():
        assert [result.tasks[t].arrive for t in route] == sorted(result.tasks[t].arrive for t in route)
        assert all(result.tasks[t].robot == robot for t in route)


# --------------------------------------------------------------------------- attention


@pytest.fixture(scope="module")
def attention(checkpoints, setting_a):
    policy = ae.load_policy(checkpoints["aehrl4"])
    context = setting_a.context("evaluation", 0, 0)
    return context, policy.attention(context)


def test_attention_map_is_humans_by_fused_tokens_and_rows_sum_to_one(attention, tmp_path):
    context, att = attention
    picture = plots.attention_map(context, att, "nav", tmp_path / "att.png")
    assert_png(picture.path)
    data = picture.data
    assert data["rows"] == [f"H{n}" for n in range(1, 6)]
    assert data["cols"] == ([f"H{n}" for n in range(1, 6)] + [f"R{n}" for n in range(1, 8)]
                            + [f"T{n}" for n in range(1, 51)])
    assert len(data["matrix"]) == 5 and all(len(row) == 62 for row in data["matrix"])
    assert all(sum(row) == pytest.approx(1.0, abs=1e-5) for row in data["matrix"])


def test_attention_map_head_and_attribute(attention, tmp_path):
    context, att = attention
    weights = att["detect"]["tasks"]
    data = plots.attention_map(context, att, "detect", tmp_path / "a.png", attribute="tasks", head=1).data
    assert len(data["rows"]) == 50
    np.testing.assert_allclose(data["matrix"], weights[1].double().numpy())
    with pytest.raises(AehrlError, match="head 9 does not exist"):
        plots.attention_map(context, att, "detect", tmp_path / "a.png", head=9)


def test_attention_map_of_an_option_without_attention_names_those_with_it(checkpoints, attention, setting_a,
                                                                          tmp_path):
    context, att = attention
    without = {o: a for o, a in att.items() if o != "robot"}
    with pytest.raises(AehrlError, match=r"option 'robot' has no attention.*nav, capture, detect"):
        plots.attention_map(context, without, "robot", tmp_path / "a.png")
    hrl = ae.load_policy(checkpoints["hrl4"]).attention(context)
    assert hrl == {}  # recurrent embedding, mean pooled: no attention at all
    with pytest.raises(AehrlError, match="options with attention: none"):
        plots.attention_map(context, hrl, "nav", tmp_path / "a.png")
    assert not (tmp_path / "a.png").exists()


# --------------------------------------------------------------------------- comparison chart


def spy_on_figure(monkeypatch) -> dict:
    """The figure a picture function draws, caught before it is saved and closed."""
    drawn = {}
    save = plots._save

    def spy(fig, path):
        drawn["figure"] = fig
        return save(fig, path)

    monkeypatch.setattr(plots, "_save", spy)
    return drawn


def _entry(values):
    from aehrl_core.evaluate.runner import summarise

    per_context = {"expected": values, "normalised": [v / 1000 for v in values], "sampled": values,
                   "makespan": [1000.0] * len(values), "seconds": [0.01] * len(values)}
    return {"summary": summarise(per_context), "per_context": per_context}


def test_comparison_chart_bars_errors_and_stars(tmp_path, monkeypatch):
    contenders = {"RA": _entry([10.0, 20.0, 15.0, 12.0]), "AtRL": _entry([300.0, 305.0, 310.0, 290.0]),
                  "AeHRL4": _entry([400.0, 410.0, 405.0, 395.0]), "HRL4": _entry([398.0, 412.0, 400.0, 401.0])}
    rows = comparison_rows(contenders)
    drawn = spy_on_figure(monkeypatch)
    picture = plots.comparison_chart(rows, tmp_path / "cmp.png", title="APS")
    assert_png(picture.path)
    data = picture.data
    assert data["labels"] == [r["model"] for r in rows] == ["AeHRL4", "HRL4", "AtRL", "RA"]
    # what the figure holds, against means and sample stds (ddof = 1) by hand
    means, stds = [402.5, 402.75, 301.25, 14.25], [6.4550, 6.2915, 8.5391, 4.3493]
    ax = drawn["figure"].axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["AeHRL4", "HRL4", "AtRL", "RA"]
    from matplotlib.container import BarContainer

    bars = next(c for c in ax.containers if isinstance(c, BarContainer))
    assert [b.get_height() for b in bars] == pytest.approx(means)
    segments = bars.errorbar.lines[2][0].get_segments()
    assert [v for (_, lo), (_, hi) in segments for v in (lo, hi)] == pytest.approx(
        [v for m, e in zip(means, stds) for v in (m - e, m + e)], abs=1e-3)
    assert [t.get_text() for t in ax.texts] == ["vs RA ****\nvs AtRL ****"]
    stars = rows[0]["tests"]
    assert stars["RA"]["stars"] == "****" and stars["AtRL"]["stars"] == "****"
    assert data["annotations"] == {"AeHRL4": "vs RA ****\nvs AtRL ****"}
    assert plots.family("AeHRL4 best-of-8") == "AeHRL" and plots.family("HRL2") == "HRL"
    assert plots.family("local_search@800") == "other"


def test_compare_stores_the_chart(tmp_path):
    import json

    from dataclasses import asdict

    from aehrl_core.evaluate.compare import compare
    from aehrl_core.evaluate.runner import FORMAT, Contender

    report = {"format": FORMAT, "setting": "setting_a", "episodes": 4, "seed": 0,
              "contenders": [{**asdict(Contender("RA", "baseline", "random")), **_entry([1.0, 2.0, 3.0, 4.0])},
                             {**asdict(Contender("AeHRL2", "learned", str(tmp_path / "ck"), setting="setting_a")),
                              **_entry([5.0, 6.0, 7.0, 9.0])}]}
    (tmp_path / "r.json").write_text(json.dumps(report))
    done = compare([tmp_path / "r.json"], tmp_path / "out")
    chart = done["setting_a"]["chart"]
    assert chart.path == tmp_path / "out" / "comparison.png"
    assert_png(chart.path)
    assert chart.data["labels"] == ["AeHRL2", "RA"]
    assert chart.data["annotations"]["AeHRL2"].startswith("vs RA ")


# --------------------------------------------------------------------------- command line
# One real subprocess per kind of outcome (success, bad input); the other bad inputs go through the same
# ``main()`` in-process, which is what the subprocess runs, without paying torch's import each time.


def test_cli_timeline_and_map(tmp_path):
    out = tmp_path / "pictures" / "timeline.png"
    proc = run_cli("plot", "timeline", f"{QUEUE}.context.json", f"{QUEUE}.plan.json", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"wrote {out}"
    assert_png(out)


def test_cli_map_in_process(capsys, tmp_path):
    out = tmp_path / "map.svg"
    proc = run_main(capsys, "plot", "map", f"{QUEUE}.context.json", f"{QUEUE}.plan.json", "--out", out,
                    "--title", "queue")
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().lstrip().startswith("<?xml")


def test_cli_attention_by_name(checkpoints, tmp_path):
    out = tmp_path / "att.png"
    proc = run_cli("plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", "--option", "detect",
                   "--attribute", "robots", "--head", "0", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"wrote {out}"
    assert_png(out)


def test_cli_attention_unknown_option_name(checkpoints, tmp_path):
    proc = run_cli("plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", "--option", "navv",
                   "--out", tmp_path / "a.png")
    assert_one_line_error(proc, "unknown option 'navv'", "did you mean 'nav'", "robot, nav, capture, detect")
    assert not (tmp_path / "a.png").exists()


def test_cli_attention_by_index(checkpoints, capsys, tmp_path):
    out = tmp_path / "att.png"
    proc = run_main(capsys, "plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", "--option", "1",
                    "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert_png(out)


@pytest.mark.parametrize("args, fragments", [
    (["--option", "4"], ["option 4 does not exist", "4 options"]),
    (["--option", "0", "--head", "x"], ["head 'x'"]),
    (["--option", "0", "--head", "2"], ["head 2 does not exist", "2 heads"]),
    (["--option", "0", "--attribute", "pois"], ["invalid choice: 'pois'"]),
])
def test_cli_attention_bad_input(checkpoints, capsys, tmp_path, args, fragments):
    proc = run_main(capsys, "plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", *args,
                    "--out", tmp_path / "a.png")
    assert_one_line_error(proc, *fragments)
    assert not (tmp_path / "a.png").exists()


def test_cli_attention_of_a_model_without_attention(checkpoints, capsys, tmp_path):
    proc = run_main(capsys, "plot", "attention", checkpoints["hrl4"], f"{QUEUE}.context.json", "--option", "nav",
                    "--out", tmp_path / "a.png")
    assert_one_line_error(proc, "option 'nav' has no attention", "options with attention: none")


@pytest.mark.parametrize("args, fragments", [
    (["timeline", f"{QUEUE}.context.json", "missing.plan.json"], ["missing.plan.json", "no such file"]),
    (["map", f"{QUEUE}.context.json", f"{QUEUE}.plan.json", "--out-typo"], ["unrecognized arguments"]),
    (["map", f"{QUEUE}.plan.json", f"{QUEUE}.plan.json"], ["plan.json"]),
    (["attention", "no-such-checkpoint", f"{QUEUE}.context.json", "--option", "0"], ["no-such-checkpoint"]),
    (["map", f"{QUEUE}.context.json", f"{QUEUE}.plan.json", "--out", "m.gif"], ["--out", "m.gif", ".png"]),
    (["pie", f"{QUEUE}.context.json"], ["invalid choice: 'pie'"]),
])
def test_cli_mission_bad_input(capsys, tmp_path, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    proc = run_main(capsys, "plot", *args, "--out", tmp_path / "x.png") if "--out" not in args else \
        run_main(capsys, "plot", *args)
    assert_one_line_error(proc, *fragments)
    assert not list(tmp_path.iterdir())
