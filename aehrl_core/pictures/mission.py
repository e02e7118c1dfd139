"""Pictures: training curve, learning curves across seeds, mission timeline and map, HCA attention heat map,
comparison bar chart, pareto front.

Each picture function returns a :class:`Picture` holding exactly the data it drew, so tests check
data, not pixels. matplotlib is imported lazily with the Agg backend (no display needed).
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aehrl_core.errors import AehrlError
from aehrl_core.train.run_folder import load_history, load_meta


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def training_curve(history: list[dict[str, Any]], path: str | Path, *, title: str = "") -> Path:
    """Training score per iteration (and its running mean) with the validation score at each check."""
    plt = _pyplot()
    from matplotlib.ticker import MaxNLocator

    its = [row["iteration"] + 1 for row in history]
    train = [row["train/score_mean"] for row in history]
    val = [(row["iteration"] + 1, row["val/score_mean"]) for row in history if "val/score_mean" in row]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(its, train, color="#9ecae1", lw=1, label="train (sampled plans)")
    if len(train) >= 5:
        w = max(5, len(train) // 20)
        smooth = [sum(train[max(0, n - w + 1):n + 1]) / len(train[max(0, n - w + 1):n + 1]) for n in range(len(train))]
        ax.plot(its, smooth, color="#3182bd", lw=2, label=f"train, mean of {w}")
    if val:
        ax.plot(*zip(*val), "o-", color="#e6550d", lw=2, ms=4, label="validation (greedy)")
    ax.set_xlabel("PPO iteration")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))  # no iteration 1.5, even for one
    ax.set_ylabel("mean expected score")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    return _save(fig, path)


@dataclass(frozen=True)
class Picture:
    """A written figure and exactly what it shows (lanes, bars, routes, matrix, ...)."""

    path: Path
    data: dict[str, Any]


def _save(fig, path: str | Path) -> Path:
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- timeline

#: bar colours by activity, robots and humans
ACTIVITY_COLOURS = {"travel": "#6baed6", "wait": "#fdd0a2", "capture": "#31a354", "return": "#bdd7e7",
                    "idle": "#f0f0f0", "nav": "#3182bd", "classify": "#e6550d"}
_EPS = 1e-9


def _interval(result, human: str, task: str, activity: str):
    return next((iv for iv in result.humans.get(human, []) if iv.task == task and iv.activity == activity), None)


def _robot_bars(context, result) -> list[tuple[str, float, float, str, str]]:
    """Per robot, in visiting order: wait for a co-driver, travel, wait for a co-capturer, capture; return; idle."""
    bars = []
    horizon = result.makespan
    for robot in context.robots:
        visits = sorted(((rec.arrive, tid, rec) for tid, rec in result.tasks.items() if rec.robot == robot.id))
        t = 0.0
        for _, tid, rec in visits:
            leg_start = t
            if rec.nav != "auto" and (iv := _interval(result, rec.nav, tid, "nav")) is not None:
                leg_start = iv.start
                if leg_start - t > _EPS:
                    bars.append((robot.id, t, leg_start, "wait", f"for {rec.nav}"))
            bars.append((robot.id, leg_start, rec.arrive, "travel",
                         tid if rec.nav == "auto" else f"{tid} {rec.nav}"))
            cap_start = rec.arrive
            if rec.capture != "auto" and (iv := _interval(result, rec.capture, tid, "capture")) is not None:
                cap_start = iv.start
                if cap_start - rec.arrive > _EPS:
                    bars.append((robot.id, rec.arrive, cap_start, "wait", f"for {rec.capture}"))
            bars.append((robot.id, cap_start, rec.capture_end, "capture",
                         tid if rec.capture == "auto" else f"{tid} {rec.capture}"))
            t = rec.capture_end
        back = result.robots.get(robot.id, t)
        if visits and back - t > _EPS:
            bars.append((robot.id, t, back, "return", "base"))
        if horizon - max(back, t) > _EPS:
            bars.append((robot.id, max(back, t), horizon, "idle", ""))
    return bars


def _p_label(task: str, rec) -> str:
    text = f"{task} {rec.p:.2f}".replace(" 0.", " .") + f"/{rec.points:g}"
    return text if rec.scored else text + " late"


def _human_bars(context, result) -> list[tuple[str, float, float, str, str]]:
    """Per human: its busy intervals (co-driving, co-capturing, classifying) and the idle gaps between them."""
    bars = []
    horizon = result.makespan
    for human in context.humans:
        t = 0.0
        for iv in result.humans.get(human.id, []):
            if iv.start - t > _EPS:
                bars.append((human.id, t, iv.start, "idle", ""))
            if iv.activity == "classify":
                label = _p_label(iv.task, result.tasks[iv.task])
            else:
                label = f"{iv.robot}>{iv.task}" if iv.activity == "nav" else f"{iv.robot} {iv.task}"
            bars.append((human.id, iv.start, iv.end, iv.activity, label))
            t = max(t, iv.end)
        if horizon - t > _EPS:
            bars.append((human.id, t, horizon, "idle", ""))
    return bars


def timeline(context, result, path: str | Path, *, title: str = "") -> Picture:
    """Gantt chart of a simulated plan: one lane per robot, then one per human, bars coloured by activity.

    Robot activities come from the task records (a leg leaves at the previous ``capture_end``, or 0),
    human ones are the busy intervals; each classification bar reads ``task P/points`` (``T3 .62/25``).
    Labels never overlap: one that would is moved to a free row of its lane, or left out if none is free.
    """
    plt = _pyplot()
    from matplotlib.patches import Patch

    bars = _robot_bars(context, result) + _human_bars(context, result)
    lanes = [r.id for r in context.robots] + [h.id for h in context.humans]
    row = {lane: n for n, lane in enumerate(lanes)}
    fig, ax = plt.subplots(figsize=(12, 1.2 + 0.45 * len(lanes)))
    small = 7 if len(result.tasks) <= 12 else 5
    # classification bars always carry their label; the others only where it fits inside the bar
    px_per_s = 0.85 * 12 * 110 / max(result.makespan, 1.0)
    char_px = 0.6 * small * 110 / 72
    bars = [(lane, s, e, a, lab if a == "classify" or (e - s) * px_per_s >= len(lab) * char_px else "")
            for lane, s, e, a, lab in bars]
    texts = {}
    for n, (lane, start, end, activity, label) in enumerate(bars):
        y = len(lanes) - 1 - row[lane]
        ax.barh(y, end - start, left=start, height=0.7, color=ACTIVITY_COLOURS.get(activity, "#969696"),
                edgecolor="#636363" if activity != "idle" else "none", lw=0.4)
        if label:
            texts[n] = ax.text((start + end) / 2, y, label, ha="center", va="center", fontsize=small, clip_on=True)
    ax.set_yticks(range(len(lanes)), list(reversed(lanes)))
    ax.axhline(len(lanes) - len(context.robots) - 0.5, color="#636363", lw=0.8)
    ax.set_xlim(0, max(result.makespan, 1.0))
    ax.set_xlabel("time (s)")
    ax.set_title(title or f"expected score {result.expected:.1f}, makespan {result.makespan:.0f} s")
    used = [a for a in ACTIVITY_COLOURS if any(b[3] == a for b in bars)]
    ax.legend(handles=[Patch(color=ACTIVITY_COLOURS[a], label=a) for a in used], loc="upper center",
              bbox_to_anchor=(0.5, -0.12 if len(lanes) > 4 else -0.25), ncol=len(used), fontsize=8, frameon=False)
    fig.tight_layout()
    dropped = _stagger(fig, ax, list(texts.values()))
    bars = [(*b[:4], "" if texts.get(n) in dropped else b[4]) for n, b in enumerate(bars)]
    return Picture(_save(fig, path), {"lanes": lanes, "bars": bars})


def _stagger(fig, ax, texts: list) -> list:
    """Move labels that would overlap their lane's previous ones to the first free row within the lane
    (its middle first, then above and below); remove those no row has room for. Returns the removed.

    Measured once the layout is final (after ``tight_layout``): text extents in pixels, in data units.
    """
    renderer = fig.canvas.get_renderer()
    to_data = ax.transData.inverted()
    placed: dict[tuple[float, float], float] = {}  # (lane, row offset) -> right edge of its last label
    dropped = []
    for text in sorted(texts, key=lambda t: t.get_position()[0] - _extent(t, renderer, to_data)[0] / 2):
        (x, lane), (width, height) = text.get_position(), _extent(text, renderer, to_data)
        pad = 0.15 * height
        rows = [k * (height + pad) * sign for k in range(int((0.5 - height / 2) // (height + pad)) + 1)
                for sign in ((1,) if k == 0 else (1, -1))]
        row = next((r for r in rows if placed.get((lane, r), -float("inf")) + pad <= x - width / 2), None)
        if row is None:
            text.remove()
            dropped.append(text)
        else:
            text.set_y(lane + row)
            placed[(lane, row)] = x + width / 2
    return dropped


def _extent(text, renderer, to_data) -> tuple[float, float]:
    """A text's (width, height) in data units."""
    box = text.get_window_extent(renderer)
    (x0, y0), (x1, y1) = to_data.transform([(box.x0, box.y0), (box.x1, box.y1)])
    return abs(x1 - x0), abs(y1 - y0)


# --------------------------------------------------------------------------- map

DIFFICULTY_MARKERS = {"easy": "o", "medium": "s", "hard": "^"}


def _routes(context, result) -> dict[str, list[str]]:
    """Each robot's tasks in visiting order (by arrival time); robots without tasks get ``[]``."""
    return {r.id: [tid for _, tid in sorted((rec.arrive, tid) for tid, rec in result.tasks.items()
                                            if rec.robot == r.id)] for r in context.robots}


def mission_map(context, result, path: str | Path, *, title: str = "") -> Picture:
    """The area: POIs (marker by difficulty, colour by who classified them), the base, each robot's route."""
    plt = _pyplot()
    from matplotlib.lines import Line2D

    routes = _routes(context, result)
    classified_by = {tid: rec.detect for tid, rec in result.tasks.items()}
    where = {t.id: (t.x, t.y) for t in context.tasks}
    base = tuple(context.base)
    cmap = plt.get_cmap("tab10")
    who = {h.id: cmap(n % 10) for n, h in enumerate(context.humans)} | {"onboard": (0.55, 0.55, 0.55, 1.0)}
    fig, ax = plt.subplots(figsize=(7.5, 7))
    rcmap = plt.get_cmap("Set2")
    for n, robot in enumerate(context.robots):
        if not routes[robot.id]:
            continue
        xs, ys = zip(*([base] + [where[t] for t in routes[robot.id]] + [base]))
        ax.plot(xs, ys, "--" if robot.type == "uav" else "-", color=rcmap(n % 8), lw=1.3, alpha=0.9,
                label=f"{robot.id} ({robot.type})", zorder=1)
    size = 60 if len(context.tasks) <= 60 else 30
    for task in context.tasks:
        ax.scatter(task.x, task.y, marker=DIFFICULTY_MARKERS[task.difficulty], s=size,
                   color=who.get(classified_by.get(task.id), "white"), edgecolor="black", lw=0.6, zorder=3)
        ax.annotate(f"{task.id}:{classified_by.get(task.id, '?')}", (task.x, task.y), xytext=(4, 4),
                    textcoords="offset points", fontsize=6 if len(context.tasks) > 20 else 8, zorder=4)
    ax.scatter(*base, marker="*", s=260, color="gold", edgecolor="black", zorder=5)
    ax.set_xlim(0, context.area[0])
    ax.set_ylim(0, context.area[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"routes and classifiers, expected score {result.expected:.1f}")
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="", marker="*", ms=12, color="gold", mec="black", label="base")]
    handles += [Line2D([], [], ls="", marker=m, color="white", mec="black", label=d)
                for d, m in DIFFICULTY_MARKERS.items()]
    handles += [Line2D([], [], ls="", marker="o", color=c, mec="black",
                       label="onboard detector" if k == "onboard" else f"classified by {k}")
                for k, c in who.items() if k in classified_by.values()]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    return Picture(_save(fig, path), {"routes": routes, "classified_by": classified_by})


# --------------------------------------------------------------------------- attention

ATTRIBUTES = ("humans", "robots", "tasks")


def attention_map(context, attention: dict[str, dict[str, Any]], option: str, path: str | Path, *,
                  attribute: str = "humans", head: int | str = "mean") -> Picture:
    """The HCA heat map of one option (the paper's Fig. 5): rows = ``attribute``'s entities, columns = fused tokens.

    Shapes: attention[option][attribute] (H, n_a, F) -> matrix (n_a, F), F = humans + robots + tasks.
    ``head`` is ``"mean"`` (over heads) or a head index.
    """
    if option not in attention:
        have = ", ".join(attention) or "none"
        raise AehrlError(f"option '{option}' has no attention weights (its encoder is not attention-based or it "
                         f"does not exist); options with attention: {have}")
    if attribute not in attention[option]:
        raise AehrlError(f"attribute '{attribute}' has no attention in option '{option}' "
                         f"(known: {', '.join(attention[option])})")
    weights = attention[option][attribute].detach().cpu().double()
    ids = {"humans": [h.id for h in context.humans], "robots": [r.id for r in context.robots],
           "tasks": [t.id for t in context.tasks]}
    rows = ids[attribute]
    cols = ids["humans"] + ids["robots"] + ids["tasks"]
    if weights.dim() != 3 or tuple(weights.shape[1:]) != (len(rows), len(cols)):
        raise AehrlError(f"attention of '{option}'/{attribute} has shape {tuple(weights.shape)}, expected "
                         f"(heads, {len(rows)}, {len(cols)}) for this context: made for another context?")
    heads = weights.shape[0]
    if head == "mean":
        matrix, which = weights.mean(0), f"mean of {heads} heads"
    else:
        if isinstance(head, str) and not head.lstrip("-").isdigit():
            raise AehrlError(f"head '{head}': use 'mean' or a head index 0..{heads - 1}")
        index = int(head)
        if not 0 <= index < heads:
            raise AehrlError(f"head {index} does not exist: option '{option}' has {heads} heads (0..{heads - 1})")
        matrix, which = weights[index], f"head {index}"
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(min(18, 2.5 + 0.2 * len(cols)), min(14, 1.8 + 0.3 * len(rows))))
    image = ax.imshow(matrix.numpy(), aspect="auto", cmap="viridis")
    for edge in (len(ids["humans"]), len(ids["humans"]) + len(ids["robots"])):
        ax.axvline(edge - 0.5, color="white", lw=1.2)
    font = 8 if len(cols) <= 30 else 5
    ax.set_xticks(range(len(cols)), cols, rotation=90, fontsize=font)
    ax.set_yticks(range(len(rows)), rows, fontsize=8 if len(rows) <= 30 else 5)
    ax.set_xlabel("fused tokens (humans, robots, tasks)")
    ax.set_title(f"option '{option}': attention of {attribute} ({which})")
    fig.colorbar(image, ax=ax, fraction=0.03, pad=0.01)
    fig.tight_layout()
    return Picture(_save(fig, path), {"rows": rows, "cols": cols, "matrix": matrix.tolist()})


# --------------------------------------------------------------------------- comparison

FAMILY_COLOURS = {"AeHRL": "#d62728", "AtHRL": "#ff7f0e", "HRL": "#2ca02c", "AtRL": "#1f77b4", "RA": "#7f7f7f",
                  "other": "#9467bd"}
_FAMILY_OF = re.compile(r"^(AeHRL|AtHRL|HRL|AtRL|RA)(?![A-Za-z])")


def family(label: str) -> str:
    """AeHRL, AtHRL, HRL, AtRL, RA or other, from a contender's label (``AeHRL4 best-of-8`` is AeHRL)."""
    m = _FAMILY_OF.match(label)
    return m.group(1) if m else "other"


def comparison_chart(rows: list[dict[str, Any]], path: str | Path, *, title: str = "") -> Picture:
    """The paper's Fig. 4: APS per model with its standard deviation; AeHRL bars carry their stars vs RA and AtRL.

    ``rows`` come from :func:`aehrl_core.evaluate.compare.comparison_rows`. Where they carry the
    scenario's upper bound, its mean over the contexts is a dashed line: the room left above each bar.
    """
    plt = _pyplot()
    from matplotlib.patches import Patch

    labels = [r["model"] for r in rows]
    heights = [float(r["aps"]) for r in rows]
    errors = [float(r["aps_std"]) for r in rows]
    annotations = {}
    for r in rows:
        marks = [f"vs {other} {r['tests'][other]['stars'] or 'n.s.'}" for other in ("RA", "AtRL")
                 if other in r.get("tests", {})]
        if family(r["model"]) == "AeHRL" and marks:
            annotations[r["model"]] = "\n".join(marks)
    families = [family(label) for label in labels]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(rows) + 2), 4.5))
    xs = range(len(rows))
    ax.bar(xs, heights, yerr=errors, capsize=4, color=[FAMILY_COLOURS[f] for f in families], edgecolor="black",
           lw=0.5)
    for x, (label, h, e) in enumerate(zip(labels, heights, errors)):
        if label in annotations:
            ax.text(x, h + e if h >= 0 else h - e, annotations[label], ha="center",
                    va="bottom" if h >= 0 else "top", fontsize=8)
    ax.axhline(0, color="black", lw=0.6)
    bound = next((float(r["bound"]) for r in rows if r.get("bound") is not None), None)
    if bound is not None:
        ax.axhline(bound, color="black", ls="--", lw=1.0, label=f"upper bound (mean) {bound:.1f}")
    ax.set_xticks(list(xs), labels, rotation=30, ha="right")
    ax.set_ylabel("APS (mean expected score)")
    ax.set_title(title)
    ax.margins(y=0.15)
    present = [f for f in FAMILY_COLOURS if f in families]
    bound_line = ax.get_legend_handles_labels()[0]  # the bound's line, when drawn
    ax.legend(handles=[Patch(color=FAMILY_COLOURS[f], label=f) for f in present] + bound_line, fontsize=8,
              frameon=False)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return Picture(_save(fig, path), {"labels": labels, "heights": heights, "errors": errors,
                                      "annotations": annotations, "bound": bound})


# --------------------------------------------------------------------------- pareto

_BUDGET = re.compile(r"@(\d+)$")


def search_budget(label: str) -> int | None:
    """The simulations of a ``local_search@N`` contender, from its label; None for any other contender and
    for a plain ``local_search`` (which runs its scenario's default)."""
    m = _BUDGET.search(label) if label.startswith("local_search") else None
    return int(m.group(1)) if m else None


def pareto(report: dict[str, Any], path: str | Path, *, title: str = "") -> Picture:
    """APS with its standard error against planning time per plan (log scale), one point per contender.

    Local search at several budgets (``local_search@250 ... @8000``) is joined into one curve, so a
    learned contender above or left of it plans better for its time. ``report`` is what
    :func:`aehrl_core.evaluate.runner.evaluate` writes (or reports pooled by
    :func:`aehrl_core.evaluate.compare.load_reports`: a contender with several training seeds in ``per_seed``
    gets the standard error of its per-seed means, the seed as the unit); its mean upper bound, if any, is a
    dashed line.
    """
    plt = _pyplot()
    points = []
    for c in report["contenders"]:
        s = c["summary"]
        if len(seeds := c.get("per_seed") or []) > 1:
            se = float(np.std([np.mean(x) for x in seeds], ddof=1) / np.sqrt(len(seeds)))
        else:
            n = max(1, len(c.get("per_context", {}).get("expected", [])) or int(s.get("n", 1)))
            se = float(s["aps_std"]) / np.sqrt(n)
        points.append((c["label"], float(s["ms_per_plan"]), float(s["aps"]), se))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    search = sorted((budget, ms, aps, se) for label, ms, aps, se in points
                    if (budget := search_budget(label)) is not None)
    if len(search) > 1:
        ax.plot([p[1] for p in search], [p[2] for p in search], color="#555555", lw=1, zorder=1,
                label="local search, budget in simulations")
    labels = []
    for label, ms, aps, se in points:
        colour = FAMILY_COLOURS[family(label)] if family(label) != "other" else "#555555"
        ax.errorbar([max(ms, 1e-3)], [aps], yerr=[se], fmt="o", color=colour, ms=5, capsize=3, zorder=2)
        labels.append(ax.annotate(label, (max(ms, 1e-3), aps), textcoords="offset points", xytext=(5, 4),
                                  fontsize=7))
    bounds = [c["summary"].get("bound_mean") for c in report["contenders"] if c["summary"].get("bound_mean")]
    if bounds:
        ax.axhline(float(bounds[0]), color="black", ls="--", lw=1.0, label=f"upper bound (mean) {bounds[0]:.1f}")
    ax.set_xscale("log")
    ax.set_xlabel("planning time per plan (ms, log scale)")
    ax.set_ylabel("APS (mean expected score) ± standard error")
    ax.set_title(title or f"{report.get('scenario', '')}: score against planning time")
    ax.grid(alpha=0.3, which="both")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, frameon=False, loc="lower right")
    fig.tight_layout()
    _unstack(fig, labels)
    return Picture(_save(fig, path), {"points": points, "search_curve": [(p[1], p[2]) for p in search]})


def _unstack(fig, labels: list) -> None:
    """Move each point label that would cover an earlier one down by its own height until it is free:
    two contenders of about the same time and score (a hybrid and the search it equals) would overlap."""
    renderer = fig.canvas.get_renderer()
    placed = []
    for label in labels:
        for _ in range(len(labels)):
            box = label.get_window_extent(renderer)
            if not any(box.overlaps(other) for other in placed):
                break
            label.xyann = (label.xyann[0], label.xyann[1] - box.height * 72 / fig.dpi - 1)
        placed.append(label.get_window_extent(renderer))


# --------------------------------------------------------------------------- learning curves across seeds

#: the disjoint phases of a training iteration (forward and backward are parts of the update)
TIME_PHASES = ("time/teacher_s", "time/rollout_s", "time/simulate_s", "time/update_s")


def curve_points(meta: dict[str, Any], history: list[dict[str, Any]]) -> list[tuple[int, float, float]]:
    """A training run's validation scores as ``(simulated plans, training seconds, score)`` up to each check.

    Plans: a PPO iteration simulates ``batch_contexts x samples_per_context`` plans, a warm-start
    iteration its teacher's ``batch_contexts x imitation.budget``; seconds: each iteration's phases
    (:data:`TIME_PHASES`), validation not counted. ``meta`` is the run's ``model.yaml``, ``history`` the
    rows of its ``metrics.jsonl``.
    """
    trainer = meta["trainer"]
    imitation = trainer.get("imitation") or {}
    warm = int(imitation.get("iterations", 0))
    plans, seconds, points = 0, 0.0, []
    for row in history:
        per_context = int(imitation["budget"]) if row["iteration"] < warm else int(trainer["samples_per_context"])
        plans += int(trainer["batch_contexts"]) * per_context
        seconds += sum(float(row.get(key, 0.0)) for key in TIME_PHASES)
        if "val/score_mean" in row:
            points.append((plans, seconds, float(row["val/score_mean"])))
    return points


#: trainer settings that change how fast a run goes, not what it learns: runs differing only in these are seeds
#: of one configuration
_NOT_CONFIG = ("threads", "workers", "iterations")


def run_curves(directories: list[str | Path]) -> dict[str, list[dict[str, Any]]]:
    """Training run folders -> ``{setting: [{"model", "seed", "points"}, ...]}``, for :func:`learning_curves`.

    ``model`` is the model's name, or, where one model comes with several trainer configurations, the
    name and the first folder of each (``AeHRL4 (run-a)``), so that only seeds of one configuration share
    a line.
    """
    runs = []
    for directory in map(Path, directories):
        meta = load_meta(directory)
        trainer = {k: v for k, v in meta["trainer"].items() if k not in _NOT_CONFIG}
        trainer["imitation"] = {k: v for k, v in (trainer.get("imitation") or {}).items() if k != "cache"}
        points = curve_points(meta, load_history(directory))
        runs.append((meta, directory.name, repr(sorted(trainer.items())), points))
    first: dict[tuple[str, str], str] = {}  #: (model, configuration) -> the folder it first came in
    for meta, name, config, _ in runs:
        first.setdefault((meta["model"], config), name)
    configurations = Counter(model for model, _ in first)
    by_setting: dict[str, list[dict[str, Any]]] = {}
    for meta, _, config, points in runs:
        model = meta["model"]
        label = model if configurations[model] == 1 else f"{model} ({first[model, config]})"
        by_setting.setdefault(meta["setting"], []).append({"model": label, "seed": meta["seed"], "points": points})
    return by_setting


def learning_curves(runs: list[dict[str, Any]], path: str | Path, *, title: str = "") -> Picture:
    """Validation score against simulated plans (left) and training seconds (right), a line per model.

    ``runs``: ``{"model": label, "seed": seed, "points": curve_points(...)}`` per training run. A model's
    line is the mean over its seeds at each validation, its band ± one standard deviation across the
    seeds (none for one seed); its seeds are cut to the validations every one of them reached, and x is
    the mean over the seeds (the same plans for every seed of one configuration; the seconds differ).
    """
    plt = _pyplot()
    by_model: dict[str, list[dict[str, Any]]] = {}
    for run in runs:
        by_model.setdefault(run["model"], []).append(run)
    lines: dict[str, dict[str, Any]] = {}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for n, (model, group) in enumerate(by_model.items()):
        checks = min(len(run["points"]) for run in group)
        if checks == 0:
            continue
        points = np.array([run["points"][:checks] for run in group], dtype=float)  # seeds x checks x 3
        mean = points.mean(axis=0)
        std = points[:, :, 2].std(axis=0, ddof=1) if len(group) > 1 else np.zeros(checks)
        seeds = sorted(run["seed"] for run in group)
        for ax, column in zip(axes, (0, 1)):
            ax.plot(mean[:, column], mean[:, 2], "o-", ms=3, lw=1.8, color=f"C{n % 10}",
                    label=f"{model}, seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}")
            if len(group) > 1:
                ax.fill_between(mean[:, column], mean[:, 2] - std, mean[:, 2] + std, color=f"C{n % 10}",
                                alpha=0.2, lw=0)
        lines[model] = {"seeds": seeds, "plans": mean[:, 0].tolist(), "seconds": mean[:, 1].tolist(),
                        "mean": mean[:, 2].tolist(), "std": std.tolist()}
    if not lines:
        plt.close(fig)
        raise AehrlError("no validation score in these runs: nothing to draw")
    axes[0].set_xlabel("simulated plans (training)")
    axes[1].set_xlabel("training seconds (validation not counted)")
    axes[0].set_ylabel("validation score (greedy), mean over seeds ± std")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8, frameon=False, loc="lower right")
    fig.suptitle(title or "learning curves")
    fig.tight_layout()
    return Picture(_save(fig, path), {"lines": lines})
