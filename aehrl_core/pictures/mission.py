"""Pictures of one simulated plan: the mission's timeline (who works on what, and when) and its map (POIs, base,
routes, who classified each POI)."""

from __future__ import annotations

from pathlib import Path

from aehrl_core.pictures.figure import Picture, pyplot, save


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
    plt = pyplot()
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
    return Picture(save(fig, path), {"lanes": lanes, "bars": bars})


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


DIFFICULTY_MARKERS = {"easy": "o", "medium": "s", "hard": "^"}


def _routes(context, result) -> dict[str, list[str]]:
    """Each robot's tasks in visiting order (by arrival time); robots without tasks get ``[]``."""
    return {r.id: [tid for _, tid in sorted((rec.arrive, tid) for tid, rec in result.tasks.items()
                                            if rec.robot == r.id)] for r in context.robots}


def mission_map(context, result, path: str | Path, *, title: str = "") -> Picture:
    """The area: POIs (marker by difficulty, colour by who classified them), the base, each robot's route."""
    plt = pyplot()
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
    return Picture(save(fig, path), {"routes": routes, "classified_by": classified_by})
