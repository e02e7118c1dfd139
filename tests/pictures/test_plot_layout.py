"""What a reader sees, read from matplotlib's own objects: the timeline's labels never overlap, the
training curve counts whole iterations."""

from __future__ import annotations

import pytest
from pictures.test_plots import spy_on_figure
from matplotlib.backends.backend_agg import FigureCanvasAgg

import aehrl_core as ae
from aehrl_core.pictures.mission import timeline
from aehrl_core.pictures.training import training_curve
from helpers import EXAMPLES


@pytest.fixture(scope="module")
def crowded():
    """Setting a's greedy plan: one operator classifies ~50 tasks, most bars narrower than their labels."""
    context = ae.load_context(EXAMPLES / "03-setting-a-random-plan.context.json")
    return context, ae.simulate(context, ae.baseline("greedy", context))


def test_timeline_labels_do_not_overlap(crowded, tmp_path, monkeypatch):
    drawn = spy_on_figure(monkeypatch)
    timeline(*crowded, tmp_path / "t.png")
    figure = drawn["figure"]
    ax = figure.axes[0]
    renderer = FigureCanvasAgg(figure).get_renderer()  # the figure is closed once saved
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts]
    lanes = {round(t.get_position()[1]) for t in ax.texts}
    assert len(boxes) >= 50 and len(lanes) >= 2  # the operator's classifications, and the robot's legs
    for n, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[n + 1:]:
            assert not box_a.overlaps(box_b), (a, b)
    rows = {t.get_position()[1] - round(t.get_position()[1]) for t in ax.texts}
    assert len(rows) > 1 and all(abs(r) < 0.5 for r in rows)  # staggered, each in its own lane


@pytest.mark.parametrize("iterations", [1, 3, 7])
def test_training_curve_ticks_are_whole_iterations(iterations, tmp_path, monkeypatch):
    drawn = spy_on_figure(monkeypatch)
    history = [{"iteration": n, "train/score_mean": 600.0 + n, **({"val/score_mean": 610.0} if n % 2 else {})}
               for n in range(iterations)]
    training_curve(history, tmp_path / "curve.png", title="t")
    ax = drawn["figure"].axes[0]
    left, right = ax.get_xlim()
    shown = [x for x in ax.get_xticks() if left <= x <= right]
    assert shown and all(float(x).is_integer() for x in shown), shown
