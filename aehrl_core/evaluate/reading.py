"""What one evaluation says, for a newcomer: a table that fits a terminal and a plain reading of it.

The full comparison (every test, the seed-level columns) stays in ``comparison.md``/``.csv``
(:mod:`aehrl_core.evaluate.compare`); this is the part ``make demo`` prints. Its tests are Welch's
two-sided t-tests on the per-context expected scores, the only ones a single training seed allows.
Every sentence of :func:`reading` is made from the contenders' numbers (who leads, by how much,
whether the test separates them, how far below the upper bound); none is text that would stay true
whatever the numbers.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from aehrl_core.evaluate.stats import stars, welch

SIGNIFICANT = 0.05  #: a gap is called significant where Welch's two-sided p is below this
WIDTH = 120  #: terminal columns the printed table fits in
PAPER = "AeHRL4"  #: the paper's model, whose comparisons (its rivals below) are the paper's experiment
RIVALS = ("RA", "AtRL", "HRL4", "AtHRL4")


@dataclass(frozen=True)
class Gap:
    """``model``'s APS minus ``other``'s on the same contexts, and Welch's two-sided p of that difference."""

    model: str
    other: str
    diff: float
    p: float

    @property
    def significant(self) -> bool:
        return self.p < SIGNIFICANT

    def verdict(self) -> str:
        """``significant (p=0.0072)`` or ``not significant (p=0.71)``."""
        return f"{'significant' if self.significant else 'not significant'} (p={self.p:.2g})"

    def cell(self) -> str:
        """The table's cell: ``+85.5 *** p=0.0076`` (the paper's stars, only where ``model`` is ahead)."""
        marks = stars(self.p) if self.diff > 0 else ""
        return f"{self.diff:+.1f} {marks}".rstrip() + f" p={self.p:.2g}"


def gap(contenders: Mapping[str, Mapping[str, Any]], model: str, other: str) -> Gap:
    """The gap between two contenders of one evaluation (``load_reports``' entries: summary and per-context scores)."""
    a, b = (contenders[name]["per_context"]["expected"] for name in (model, other))
    p = welch(a, b)[2]
    return Gap(model, other, contenders[model]["summary"]["aps"] - contenders[other]["summary"]["aps"], p)


def _aps(contenders: Mapping[str, Mapping[str, Any]], name: str) -> float:
    return contenders[name]["summary"]["aps"]


def ranked(contenders: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The contenders by APS, highest first (ties by name, so the order is the same every run)."""
    return sorted(contenders, key=lambda name: (-_aps(contenders, name), name))


def learned(contenders: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The trained models among the contenders, by APS, highest first."""
    return [name for name in ranked(contenders) if contenders[name].get("kind") == "learned"]


def table(contenders: Mapping[str, Mapping[str, Any]], *, lead: str | None, setting: str) -> str:
    """The printed table: one row per contender, highest APS first, its APS and ratios, and the gaps of ``lead`` and of
    the paper's model to it. No timings, so two runs with the same seeds print it digit for digit (see
    :func:`planning_times`). Fits :data:`WIDTH` columns for this project's labels."""
    search = _search(contenders)
    testers = [name for name in dict.fromkeys((lead, PAPER)) if name in contenders]
    order = ranked(contenders)
    episodes = len(next(iter(contenders.values()))["per_context"]["expected"])
    head = ["model", "APS ± std", "÷ bound", "÷ LS" if search else "÷ —", *(f"{name} vs it" for name in testers)]
    lines = [f"{setting}, {episodes} unseen contexts, one training seed. Gaps: the APS difference and Welch's "
             "two-sided t-test on", "the per-context scores (* p<0.1, ** p<0.05, *** p<0.01, **** p<0.001, only "
             "where ahead)" + (f"; LS: {search}" if search else "") + ".", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in order:
        s = contenders[name]["summary"]
        to_bound = f"{s['ratio_to_bound']:.3f}" if "ratio_to_bound" in s else ""
        to_search = f"{s['aps'] / _aps(contenders, search):.3f}" if search and _aps(contenders, search) else ""
        cells = [gap(contenders, tester, name).cell() if tester != name else "" for tester in testers]
        lines.append(f"| {name} | {s['aps']:.1f} ± {s['aps_std']:.1f} | {to_bound} | {to_search} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def planning_times(contenders: Mapping[str, Mapping[str, Any]]) -> str:
    """Each contender's wall-clock planning time per plan, fastest first (this machine, this run: not in the table)."""
    order = sorted(contenders, key=lambda name: (contenders[name]["summary"]["ms_per_plan"], name))
    return textwrap.fill("planning time per plan (ms, this run): " + ", ".join(
        f"{name} {contenders[name]['summary']['ms_per_plan']:.1f}" for name in order), width=WIDTH)


def _search(contenders: Mapping[str, Mapping[str, Any]]) -> str | None:
    """The local search with the largest budget, the table's yardstick."""
    searches = [name for name in contenders if name.startswith("local_search")]
    return max(searches, key=lambda name: int(name.partition("@")[2] or 0), default=None)


def reading(contenders: Mapping[str, Mapping[str, Any]], *, lead: str | None) -> list[str]:
    """Three or four sentences that say what the table says: who leads and by how much, significant or not; the
    lead planner against the paper's models; the paper's model against its rivals; how far below the upper bound."""
    order = ranked(contenders)
    if len(order) < 2:
        return []
    top, second = order[0], order[1]
    first = gap(contenders, top, second)
    episodes = len(contenders[top]["per_context"]["expected"])
    sentences = [f"{top} leads on these {episodes} contexts with an APS of {_aps(contenders, top):.1f}, "
                 f"{first.diff:.1f} above {second} ({_aps(contenders, second):.1f}): {first.verdict()}."]
    paper = [name for name in learned(contenders) if name in (PAPER, *RIVALS)]
    if lead in contenders and lead not in paper and paper:
        against = gap(contenders, lead, paper[0])
        sentences.append(f"The lead planner {lead} ({_aps(contenders, lead):.1f}) is {abs(against.diff):.1f} "
                         f"{'above' if against.diff >= 0 else 'below'} {paper[0]}, the best of the paper's models "
                         f"here ({_aps(contenders, paper[0]):.1f}): {against.verdict()}.")
    if PAPER in contenders:
        gaps = [gap(contenders, PAPER, rival) for rival in RIVALS if rival in contenders]
        parts = [f"{abs(g.diff):.1f} {'ahead of' if g.diff >= 0 else 'behind'} {g.other} "
                 f"({'significant' if g.significant else 'not significant'}, p={g.p:.2g})"
                 for g in sorted(gaps, key=lambda g: -g.diff)]
        if parts:
            sentences.append(f"In the paper's comparison {PAPER} is " + ", ".join(parts[:-1])
                             + (" and " if len(parts) > 1 else "") + parts[-1] + ".")
    models = learned(contenders)
    if models:
        best = models[0]
        ratio = contenders[best]["summary"].get("ratio_to_bound")
        if ratio is None:
            sentences.append(f"The scenario gives no upper bound on the score, so how far {best} is from the best "
                             "possible plan is unknown.")
        else:
            closest = max(contenders, key=lambda name: contenders[name]["summary"].get("ratio_to_bound", -1.0))
            near = contenders[closest]["summary"]["ratio_to_bound"]
            tail = ("" if closest == best else
                    f"; the closest of all, {closest}, reaches {near:.3f} ({100 * (1 - near):.1f} % below)")
            sentences.append(f"The best learned model, {best}, reaches {ratio:.3f} of the upper bound on the score "
                             f"on average, {100 * (1 - ratio):.1f} % below it{tail}.")
    return sentences


def wrapped(sentences: Sequence[str], width: int = WIDTH) -> str:
    """The sentences as one paragraph, wrapped to ``width`` columns."""
    return textwrap.fill(" ".join(sentences), width=width)
