"""Pictures of an evaluation's comparison: APS per model with its stars (the paper's Fig. 4) and the pareto front of
APS against planning time, local search's budgets joined into one curve."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from aehrl_core.errors import ArgumentError
from aehrl_core.pictures.figure import Picture, pyplot, save
from aehrl_core.planning.decoding import ContenderName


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
    plt = pyplot()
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
    return Picture(save(fig, path), {"labels": labels, "heights": heights, "errors": errors,
                                      "annotations": annotations, "bound": bound})


def search_budget(label: str) -> int | None:
    """The simulations of a ``local_search@N`` contender, from its label; None for any other contender and
    for a plain ``local_search`` (which runs its scenario's default)."""
    try:
        named = ContenderName.parse(label)
    except ArgumentError:  # a label that is no name (``local_search@800 (run-b)``, two of one name told apart)
        return None
    return named.budget if named.name == "local_search" else None


def pareto(report: dict[str, Any], path: str | Path, *, title: str = "") -> Picture:
    """APS with its standard error against planning time per plan (log scale), one point per contender.

    Local search at several budgets (``local_search@250 ... @8000``) is joined into one curve, so a
    learned contender above or left of it plans better for its time. ``report`` is what
    :func:`aehrl_core.evaluate.runner.evaluate` writes (or reports pooled by
    :func:`aehrl_core.evaluate.compare.load_reports`: a contender with several training seeds in ``per_seed``
    gets the standard error of its per-seed means, the seed as the unit); its mean upper bound, if any, is a
    dashed line.
    """
    plt = pyplot()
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
    return Picture(save(fig, path), {"points": points, "search_curve": [(p[1], p[2]) for p in search]})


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
