"""What a plain reading (``aehrl_core.evaluate.reading``) claims, read back from its words and held to the table it
was printed with: who leads and by how much, the gaps and their significance, the ratios to the upper bound.

Numbers the table shows are checked against the table's text; a p-value the table has no cell for is
recomputed from the contenders (Welch's test on their per-context scores).
"""

from __future__ import annotations

import re
from typing import Any

from aehrl_core.evaluate.reading import PAPER, RIVALS, SIGNIFICANT
from aehrl_core.evaluate.stats import welch

NUMBER = r"-?\d+(?:\.\d+)?"
P = r"[0-9.e+-]+"
SIG = r"(?P<sig>(?:not )?significant) \(p=(?P<p>" + P + r")\)"
LEADS = re.compile(rf"(?P<top>\S+) leads on these (?P<n>\d+) contexts with an APS of (?P<aps>{NUMBER}), "
                   rf"(?P<diff>{NUMBER}) above (?P<second>\S+) \((?P<aps2>{NUMBER})\): {SIG}\.")
LEAD = re.compile(rf"The lead planner (?P<lead>\S+) \((?P<aps>{NUMBER})\) is (?P<diff>{NUMBER}) (?P<dir>above|below) "
                  rf"(?P<paper>\S+), the best of the paper's models here \((?P<aps2>{NUMBER})\): {SIG}\.")
PAPER_GAP = re.compile(rf"(?P<diff>{NUMBER}) (?P<dir>ahead of|behind) (?P<rival>\S+) "
                       rf"\((?P<sig>(?:not )?significant), p=(?P<p>{P})\)")
BOUND = re.compile(rf"The best learned model, (?P<best>\S+), reaches (?P<ratio>{NUMBER}) of the upper bound on the "
                   rf"score on average, (?P<pct>{NUMBER}) % below it(?:; the closest of all, (?P<close>\S+), reaches "
                   rf"(?P<ratio2>{NUMBER}) \((?P<pct2>{NUMBER}) % below\))?\.")
CELL = re.compile(rf"^(?P<diff>[+-]{NUMBER})(?: \*+)? p=(?P<p>{P})$")


def parse_table(text: str) -> tuple[list[str], dict[str, dict[str, Any]]]:
    """The printed table's testers (``X vs it`` columns) and rows: APS, ÷ bound and each tester's cell (diff, p)."""
    lines = [line for line in text.splitlines() if line.startswith("| ")]
    head = [cell.strip() for cell in lines[0].strip("|").split("|")]
    first = next(n for n, cell in enumerate(head) if cell.endswith(" vs it"))
    testers = [cell.removesuffix(" vs it") for cell in head[first:]]
    rows = {}
    for line in lines[1:]:
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        gaps = {}
        for tester, cell in zip(testers, cells[first:]):
            if cell:
                m = CELL.match(cell)
                assert m, f"unreadable cell {cell!r}"
                gaps[tester] = (float(m["diff"]), float(m["p"]))
        rows[cells[0]] = {"aps": cells[1].split(" ± ")[0], "bound": cells[2], "gaps": gaps}
    return testers, rows


def _p_of(rows, contenders, a: str, b: str) -> float:
    """The table's p of a against b (either way round), else Welch's test recomputed."""
    for x, y in ((a, b), (b, a)):
        if x in rows.get(y, {}).get("gaps", {}):
            return rows[y]["gaps"][x][1]
    return welch(contenders[a]["per_context"]["expected"], contenders[b]["per_context"]["expected"])[2]


def _same_p(said: str, p: float) -> bool:
    return f"{p:.2g}" == said or abs(float(said) - p) <= 1e-12


def disagreements(table_text: str, paragraph: str, contenders: dict[str, Any]) -> list[str]:
    """Every claim of ``paragraph`` that the table (or, for a p it has no cell for, the contenders) contradicts;
    and every claim that is missing where the table has what it needs."""
    text = " ".join(paragraph.split())
    testers, rows = parse_table(table_text)
    aps = {name: float(row["aps"]) for name, row in rows.items()}
    order = sorted(aps, key=lambda name: (-aps[name], name))
    wrong: list[str] = []

    def sig_agrees(m, p: float, what: str) -> None:
        if not _same_p(m["p"], p):
            wrong.append(f"{what}: p={m['p']}, the table's is {p:.2g}")
        if (m["sig"] == "significant") != (p < SIGNIFICANT):
            wrong.append(f"{what}: called {m['sig']} at p={p:.2g}")

    def diff_agrees(said: float, a: str, b: str, what: str) -> None:
        if abs(said - abs(aps[a] - aps[b])) > 0.1 + 1e-9:
            wrong.append(f"{what}: a gap of {said}, the table's APS differ by {aps[a] - aps[b]:.1f}")

    m = LEADS.search(text)
    if m is None:
        wrong.append("no sentence says who leads")
    else:
        if m["top"] != order[0] or m["second"] != order[1]:
            wrong.append(f"says {m['top']} leads before {m['second']}; the table: {order[0]}, then {order[1]}")
        else:
            if (m["aps"], m["aps2"]) != (rows[order[0]]["aps"], rows[order[1]]["aps"]):
                wrong.append(f"the leaders' APS {m['aps']}, {m['aps2']} are not the table's")
            diff_agrees(float(m["diff"]), order[0], order[1], "the lead")
            sig_agrees(m, _p_of(rows, contenders, order[0], order[1]), "the lead")
        if int(m["n"]) != len(next(iter(contenders.values()))["per_context"]["expected"]):
            wrong.append(f"says {m['n']} contexts")
    paper = [name for name in order if name in (PAPER, *RIVALS)]
    lead = testers[0] if testers and testers[0] != PAPER else None
    m = LEAD.search(text)
    if lead and paper and m is None:
        wrong.append("no sentence puts the lead planner beside the paper's models")
    elif m is not None:
        if m["lead"] != lead or m["paper"] != paper[0]:
            wrong.append(f"compares {m['lead']} with {m['paper']}; the table's lead is {lead}, the paper's best "
                         f"{paper[0]}")
        else:
            if (aps[lead] >= aps[paper[0]]) != (m["dir"] == "above"):
                wrong.append(f"says {lead} is {m['dir']} {paper[0]}")
            diff_agrees(float(m["diff"]), lead, paper[0], "the lead planner")
            sig_agrees(m, rows[paper[0]]["gaps"][lead][1], "the lead planner")
    said = {g["rival"]: g for g in PAPER_GAP.finditer(text)}
    if PAPER in testers:
        for rival in RIVALS:
            if rival not in rows:
                continue
            g = said.get(rival)
            if g is None:
                wrong.append(f"nothing said of {PAPER} against {rival}")
                continue
            diff, p = rows[rival]["gaps"][PAPER]
            if (diff >= 0) != (g["dir"] == "ahead of") or abs(float(g["diff"]) - abs(diff)) > 1e-9:
                wrong.append(f"{PAPER} {g['dir']} {rival} by {g['diff']}; the table: {diff:+.1f}")
            sig_agrees(g, p, f"{PAPER} against {rival}")
    learned = [name for name in order if contenders[name].get("kind") == "learned"]
    m = BOUND.search(text)
    bounds = {name: float(row["bound"]) for name, row in rows.items() if row["bound"]}
    if learned and bounds and m is None:
        wrong.append("nothing said of the upper bound")
    elif m is not None:
        if m["best"] != learned[0]:
            wrong.append(f"says the best learned model is {m['best']}; the table's is {learned[0]}")
        elif m["ratio"] != rows[learned[0]]["bound"]:
            wrong.append(f"{m['best']} at {m['ratio']} of the bound; the table: {rows[learned[0]]['bound']}")
        if abs(float(m["pct"]) - 100 * (1 - float(m["ratio"]))) > 0.1 + 1e-9:
            wrong.append(f"{m['ratio']} of the bound is not {m['pct']} % below it")
        closest = max(bounds, key=bounds.get)
        if (m["close"] or m["best"]) != closest and bounds[closest] > bounds[m["close"] or m["best"]]:
            wrong.append(f"the closest to the bound is {closest} ({bounds[closest]}), not {m['close'] or m['best']}")
    return wrong
