"""Pictures. Each function returns the data it drew, so tests check data, not pixels."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def training_curve(history: list[dict[str, Any]], path: str | Path, *, title: str = "") -> Path:
    """Training score per iteration (and its running mean) with the validation score at each check."""
    plt = _pyplot()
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
    ax.set_ylabel("mean expected score")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
