"""What every picture shares: matplotlib with the Agg backend (imported when a picture is drawn, no display
needed), the written file, and :class:`Picture`, the data a picture drew, so tests check data, not pixels."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


def pyplot():
    """matplotlib's pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@dataclass(frozen=True)
class Picture:
    """A written figure and exactly what it shows (lanes, bars, routes, matrix, ...)."""

    path: Path
    data: dict[str, Any]


def save(fig, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (its folder made) and close it."""
    plt = pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
