"""Training pictures: one run's curve (``curve.png``, written at its end) and learning curves across seeds
(validation score against simulated plans and training seconds, a line per model)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from aehrl_core.errors import AehrlError
from aehrl_core.pictures.figure import Picture, pyplot, save
from aehrl_core.train.run_folder import load_history, load_meta


def training_curve(history: list[dict[str, Any]], path: str | Path, *, title: str = "") -> Path:
    """Training score per iteration (and its running mean) with the validation score at each check."""
    plt = pyplot()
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
    return save(fig, path)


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
    plt = pyplot()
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
    return Picture(save(fig, path), {"lines": lines})
