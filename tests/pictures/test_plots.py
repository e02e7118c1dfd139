"""Pictures: each one is a readable PNG and its data is what docs/model.md §4 and §7 say it should show."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aehrl_core as ae
from aehrl_core.errors import AehrlError
from aehrl_core.pictures.attention import attention_map
from aehrl_core.pictures.comparison import comparison_chart, family
from aehrl_core.pictures.mission import mission_map, timeline
from aehrl_core.evaluate.compare import comparison_rows
from helpers import EXAMPLES, TINY, assert_one_line_error, run_cli

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
QUEUE = EXAMPLES / "02-queue-for-one-operator"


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
# Read back from the figure's artists (bars, tick labels, texts, legend) and compared with the queue
# example worked by hand: H1 skill 0.2 is a low operator, H2 skill 0.6 a high one; R1 (ugv) is driven
# by H1 500 m at 4 m/s to T1, H2 co-captures it (high) and classifies it (hard: 95 s); R2 (uav) waits
# for H1 until 125 s, is driven 600 m at 10 m/s to T2 (onboard), flies alone 1612 m at 15 m/s to T3,
# H1 co-captures (low), H2 classifies it (medium: 125 s); both return at auto speed (6 and 15 m/s).

_LEG_T2_T3 = math.dist((1000, 400), (200, 1800)) / 15
_AT_T3 = 195 + _LEG_T2_T3
_R1_BACK, _R2_BACK = 135 + 500 / 6, _AT_T3 + 10 + math.dist((200, 1800), (1000, 1000)) / 15
_END = _AT_T3 + 10 + 125  # H2's classification of T3 ends last
QUEUE_LANES = {  # lane: [(start, end, activity)], by hand
    "R1": [(0, 125, "travel"), (125, 135, "capture"), (135, _R1_BACK, "return"), (_R1_BACK, _END, "idle")],
    "R2": [(0, 125, "wait"), (125, 185, "travel"), (185, 195, "capture"), (195, _AT_T3, "travel"),
           (_AT_T3, _AT_T3 + 10, "capture"), (_AT_T3 + 10, _R2_BACK, "return"), (_R2_BACK, _END, "idle")],
    "H1": [(0, 125, "nav"), (125, 185, "nav"), (185, _AT_T3, "idle"), (_AT_T3, _AT_T3 + 10, "capture"),
           (_AT_T3 + 10, _END, "idle")],
    "H2": [(0, 125, "idle"), (125, 135, "capture"), (135, 230, "classify"), (230, _AT_T3 + 10, "idle"),
           (_AT_T3 + 10, _END, "classify")],
}


def _drawn(monkeypatch, draw, *args, **kwargs):
    """The figure a picture function draws (caught before it is saved and closed), and its Picture."""
    drawn = spy_on_figure(monkeypatch)
    picture = draw(*args, **kwargs)
    assert_png(picture.path)
    return drawn["figure"], picture


def _lanes_of(ax) -> dict[str, list[tuple[float, float, str]]]:
    """Every bar of a timeline figure as (start, end, activity) per lane: the lane from the bar's y and the
    y tick labels, the activity from its colour and the legend's."""
    from matplotlib.colors import to_hex
    from matplotlib.patches import Rectangle

    names = {round(y): label.get_text() for y, label in zip(ax.get_yticks(), ax.get_yticklabels())}
    legend = ax.get_legend()
    activity = {to_hex(h.get_facecolor()): t.get_text() for h, t in zip(legend.legend_handles, legend.get_texts())}
    lanes: dict[str, list] = {}
    for bar in sorted((p for p in ax.patches if isinstance(p, Rectangle)), key=lambda p: (p.get_y(), p.get_x())):
        lane = names[round(bar.get_y() + bar.get_height() / 2)]
        lanes.setdefault(lane, []).append((bar.get_x(), bar.get_x() + bar.get_width(),
                                           activity[to_hex(bar.get_facecolor())]))
    return lanes


def test_timeline_draws_each_lane_as_worked_by_hand(queue, tmp_path, monkeypatch):
    context, result = queue
    figure, picture = _drawn(monkeypatch, timeline, context, result, tmp_path / "timeline.png")
    assert picture.path == tmp_path / "timeline.png"
    ax = figure.axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["H2", "H1", "R2", "R1"]  # robots on top, then humans
    lanes = _lanes_of(ax)
    assert list(lanes) == ["H2", "H1", "R2", "R1"]
    for lane, bars in QUEUE_LANES.items():
        assert [a for _, _, a in lanes[lane]] == [a for _, _, a in bars], lane
        assert [v for s, e, _ in lanes[lane] for v in (s, e)] == pytest.approx(
            [v for s, e, _ in bars for v in (s, e)], abs=1e-6), lane
    assert ax.get_xlim() == pytest.approx((0, _END))
    (separator,) = [line for line in ax.lines if len(set(line.get_ydata())) == 1]
    assert separator.get_ydata()[0] == pytest.approx(1.5)  # between the robots' lanes and the humans'


def test_timeline_classification_bars_read_p_and_points(queue, examples, tmp_path, monkeypatch):
    context, result = queue
    figure, _ = _drawn(monkeypatch, timeline, context, result, tmp_path / "t.png")
    ax = figure.axes[0]
    p = {t: examples["02-queue-for-one-operator"]["tasks"][t]["p"] for t in ("T1", "T3")}
    assert round(p["T1"], 2) == 0.70 and round(p["T3"], 2) == 0.82
    texts = {t.get_text(): t.get_position() for t in ax.texts}
    h2 = 0  # the bottom lane
    assert texts["T1 .70/35"] == pytest.approx(((135 + 230) / 2, h2))  # hard: 35 points
    assert texts["T3 .82/25"] == pytest.approx(((_AT_T3 + 10 + _END) / 2, h2))  # medium: 25 points
    lanes = _lanes_of(ax)
    by_y = {round(y): label.get_text() for y, label in zip(ax.get_yticks(), ax.get_yticklabels())}
    for text, (x, y) in texts.items():  # every label sits at the middle of a bar of its lane
        assert any(x == pytest.approx((s + e) / 2) for s, e, _ in lanes[by_y[round(y)]]), text


# --------------------------------------------------------------------------- map


def _nearest_neighbour(start, points: dict[str, tuple[float, float]]) -> list[str]:
    """The default route of docs/model.md §3, written again here: nearest first, ties to the task listed first."""
    left, here, route = dict(points), start, []
    while left:
        nearest = min(left, key=lambda t: math.dist(here, left[t]))  # min keeps the first of equals
        route.append(nearest)
        here = left.pop(nearest)
    return route


def _map_artists(ax):
    """(routes drawn as lines: label -> (vertices, line style); markers: position -> face colour; annotations)."""
    from matplotlib.colors import to_hex

    lines = {line.get_label(): (list(zip(line.get_xdata(), line.get_ydata())), line.get_linestyle())
             for line in ax.lines}
    markers = {tuple(map(float, c.get_offsets()[0])): to_hex(c.get_facecolor()[0]) for c in ax.collections}
    notes = {a.get_text(): tuple(a.xy) for a in ax.texts}
    return lines, markers, notes


def test_mission_map_draws_the_routes_and_classifiers_by_hand(queue, tmp_path, monkeypatch):
    context, result = queue
    figure, _ = _drawn(monkeypatch, mission_map, context, result, tmp_path / "map.png")
    ax = figure.axes[0]
    lines, markers, notes = _map_artists(ax)
    base, t1, t2, t3 = (1000.0, 1000.0), (1500.0, 1000.0), (1000.0, 400.0), (200.0, 1800.0)
    assert lines == {"R1 (ugv)": ([base, t1, base], "-"), "R2 (uav)": ([base, t2, t3, base], "--")}
    assert set(markers) == {base, t1, t2, t3}
    assert markers[t1] == markers[t3] != markers[t2]  # H2 classifies T1 and T3, T2 is onboard
    assert notes == {"T1:H2": t1, "T2:onboard": t2, "T3:H2": t3}
    from matplotlib.colors import to_hex

    legend = {t.get_text(): h for h, t in zip(ax.get_legend().legend_handles, ax.get_legend().get_texts())}
    assert to_hex(legend["classified by H2"].get_markerfacecolor()) == markers[t1]
    assert to_hex(legend["onboard detector"].get_markerfacecolor()) == markers[t2]
    assert "classified by H1" not in legend  # H1 classifies nothing
    assert (ax.get_xlim(), ax.get_ylim()) == ((0, 2000), (0, 2000))


def test_mission_map_of_a_setting_a_plan_draws_every_route_in_nearest_neighbour_order(tmp_path, monkeypatch):
    import json

    stem = EXAMPLES / "03-setting-a-random-plan"
    context = ae.load_context(f"{stem}.context.json")
    plan = json.loads((stem.parent / f"{stem.name}.plan.json").read_text())
    assert "routes" not in plan  # every robot takes its default route
    figure, _ = _drawn(monkeypatch, mission_map, context, ae.simulate(context, f"{stem}.plan.json"),
                       tmp_path / "map.png")
    lines, markers, notes = _map_artists(figure.axes[0])
    where = {t["id"]: (t["x"], t["y"]) for t in json.loads((stem.parent / f"{stem.name}.context.json").read_text())[
        "tasks"]}
    base = tuple(map(float, context.base))
    robots = {r.id: r.type for r in context.robots}
    expected = {}
    for robot, kind in robots.items():
        mine = {a["task"]: where[a["task"]] for a in plan["assignments"] if a["robot"] == robot}
        if mine:  # in context order, for the tie rule
            mine = {t: mine[t] for t in where if t in mine}
            route = [base] + [where[t] for t in _nearest_neighbour(base, mine)] + [base]
            expected[f"{robot} ({kind})"] = (route, "--" if kind == "uav" else "-")
    assert lines == expected
    assert len(markers) == 51  # 50 POIs and the base
    detect = {a["task"]: a["detect"] for a in plan["assignments"]}
    assert notes == {f"{t}:{detect[t]}": xy for t, xy in where.items()}


# --------------------------------------------------------------------------- attention


@pytest.fixture(scope="module")
def attention(checkpoints, setting_a):
    policy = ae.load_policy(checkpoints["aehrl4"])
    context = setting_a.context("evaluation", 0, 0)
    return context, policy.attention(context)


def test_attention_map_is_humans_by_fused_tokens_and_rows_sum_to_one(attention, tmp_path, monkeypatch):
    context, att = attention
    figure, _ = _drawn(monkeypatch, attention_map, context, att, "nav", tmp_path / "att.png")
    ax, colourbar = figure.axes
    (image,) = ax.images
    shown = np.asarray(image.get_array())
    np.testing.assert_allclose(shown, att["nav"]["humans"].double().numpy().mean(axis=0), rtol=0, atol=1e-12)
    assert shown.shape == (5, 62)
    np.testing.assert_allclose(shown.sum(axis=1), 1.0, atol=1e-5)  # softmax rows, averaged over heads
    assert [t.get_text() for t in ax.get_yticklabels()] == [f"H{n}" for n in range(1, 6)]
    assert [t.get_text() for t in ax.get_xticklabels()] == ([f"H{n}" for n in range(1, 6)] + [f"R{n}" for n in
                                                            range(1, 8)] + [f"T{n}" for n in range(1, 51)])
    assert sorted(line.get_xdata()[0] for line in ax.lines) == [4.5, 11.5]  # humans | robots | tasks
    assert colourbar.get_ylim() == pytest.approx((shown.min(), shown.max()))


def test_attention_map_head_and_attribute(attention, tmp_path, monkeypatch):
    context, att = attention
    figure, _ = _drawn(monkeypatch, attention_map, context, att, "detect", tmp_path / "a.png",
                       attribute="tasks", head=1)
    ax = figure.axes[0]
    np.testing.assert_array_equal(np.asarray(ax.images[0].get_array()), att["detect"]["tasks"][1].double().numpy())
    assert [t.get_text() for t in ax.get_yticklabels()] == [f"T{n}" for n in range(1, 51)]
    assert "head 1" in ax.get_title()
    with pytest.raises(AehrlError, match="head 9 does not exist"):
        attention_map(context, att, "detect", tmp_path / "a.png", head=9)


def test_attention_map_of_an_option_without_attention_names_those_with_it(checkpoints, attention, setting_a,
                                                                          tmp_path):
    context, att = attention
    without = {o: a for o, a in att.items() if o != "robot"}
    with pytest.raises(AehrlError, match=r"option 'robot' has no attention.*nav, capture, detect"):
        attention_map(context, without, "robot", tmp_path / "a.png")
    hrl = ae.load_policy(checkpoints["hrl4"]).attention(context)
    assert hrl == {}  # recurrent embedding, mean pooled: no attention at all
    with pytest.raises(AehrlError, match="options with attention: none"):
        attention_map(context, hrl, "nav", tmp_path / "a.png")
    assert not (tmp_path / "a.png").exists()


# --------------------------------------------------------------------------- comparison chart


def spy_on_figure(monkeypatch) -> dict:
    """The figure a picture function draws, caught as it is saved (before it is closed)."""
    from matplotlib.figure import Figure

    drawn = {}
    savefig = Figure.savefig

    def spy(fig, *args, **kwargs):
        drawn["figure"] = fig
        return savefig(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", spy)
    return drawn


def _entry(values):
    from aehrl_core.evaluate.report import summarise

    per_context = {"expected": values, "normalised": [v / 1000 for v in values], "sampled": values,
                   "makespan": [1000.0] * len(values), "seconds": [0.01] * len(values)}
    return {"summary": summarise(per_context), "per_context": per_context}


def test_comparison_chart_bars_errors_and_stars(tmp_path, monkeypatch):
    contenders = {"RA": _entry([10.0, 20.0, 15.0, 12.0]), "AtRL": _entry([300.0, 305.0, 310.0, 290.0]),
                  "AeHRL4": _entry([400.0, 410.0, 405.0, 395.0]), "HRL4": _entry([398.0, 412.0, 400.0, 401.0])}
    rows = comparison_rows(contenders)
    drawn = spy_on_figure(monkeypatch)
    picture = comparison_chart(rows, tmp_path / "cmp.png", title="APS")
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
    assert family("AeHRL4 best-of-8") == "AeHRL" and family("HRL2") == "HRL"
    assert family("local_search@800") == "other"


def test_compare_stores_the_chart(tmp_path):
    import json

    from aehrl_core.evaluate.compare import compare
    from aehrl_core.evaluate.contenders import Contender
    from aehrl_core.evaluate.report import FORMAT

    report = {"format": FORMAT, "setting": "setting_a", "episodes": 4, "seed": 0,
              "contenders": [{**Contender("RA", "baseline", "random").row(), **_entry([1.0, 2.0, 3.0, 4.0])},
                             {**Contender("AeHRL2", "learned", str(tmp_path / "ck"), setting="setting_a").row(),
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


def test_cli_map_in_process(tmp_path):
    out = tmp_path / "map.svg"
    proc = run_cli("plot", "map", f"{QUEUE}.context.json", f"{QUEUE}.plan.json", "--out", out,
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


def test_cli_attention_by_index(checkpoints, tmp_path):
    out = tmp_path / "att.png"
    proc = run_cli("plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", "--option", "1",
                   "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert_png(out)


@pytest.mark.parametrize("args, fragments", [
    (["--option", "4"], ["option 4 does not exist", "4 options"]),
    (["--option", "0", "--head", "x"], ["head 'x'"]),
    (["--option", "0", "--head", "2"], ["head 2 does not exist", "2 heads"]),
    (["--option", "0", "--attribute", "pois"], ["invalid choice: 'pois'"]),
])
def test_cli_attention_bad_input(checkpoints, tmp_path, args, fragments):
    proc = run_cli("plot", "attention", checkpoints["aehrl4"], f"{QUEUE}.context.json", *args,
                   "--out", tmp_path / "a.png")
    assert_one_line_error(proc, *fragments)
    assert not (tmp_path / "a.png").exists()


def test_cli_attention_of_a_model_without_attention(checkpoints, tmp_path):
    proc = run_cli("plot", "attention", checkpoints["hrl4"], f"{QUEUE}.context.json", "--option", "nav",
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
def test_cli_mission_bad_input(tmp_path, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    proc = run_cli("plot", *args, "--out", tmp_path / "x.png") if "--out" not in args else \
        run_cli("plot", *args)
    assert_one_line_error(proc, *fragments)
    assert not list(tmp_path.iterdir())
