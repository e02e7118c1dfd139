"""``aehrl compare``: the paper's comparison (Fig. 4) from evaluation reports of one setting.

Each AeHRL variant is tested against its HRL and AtHRL ablations (same number of options) and
against the baselines RA and AtRL with Welch's two-sided t-test on the per-context expected scores,
starred as in the paper. Non-learning references (greedy, local_search) are extra rows with every
model's ratio to local_search, and every row has its mean ratio to the scenario's upper bound on
each context's score (where the reports carry one). Output: ``comparison.md``, ``comparison.csv``
and ``comparison.png``.
"""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aehrl_core.errors import AehrlError
from aehrl_core.evaluate.plots import comparison_chart
from aehrl_core.evaluate.runner import FORMAT, summarise
from aehrl_core.evaluate.stats import paired, stars, welch

_FAMILY = re.compile(r"^(AeHRL|AtHRL|HRL)(\d+)$")


def load_reports(paths: Sequence[str | Path]) -> dict[str, dict[str, Any]]:
    """Contenders per setting from evaluation reports; one model in several reports is pooled as seeds.

    Reports of one setting must share their contexts (episodes and evaluation seed). A label found in
    several of them (one report per seed, as ``aehrl sweep`` writes them) becomes one contender: the
    per-context arrays concatenated, the summary recomputed, ``seeds`` counted. The same contender
    twice (same kind, source, budget and samples: a duplicate, not a seed) is an error.
    """
    by_setting: dict[str, dict[str, Any]] = {}
    seen: dict[tuple[str, str], set[tuple]] = {}
    for path in paths:
        path = Path(path)
        try:
            report = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise AehrlError(f"{path}: not a readable evaluation report ({exc})") from None
        if not isinstance(report, dict) or report.get("format") != FORMAT:
            raise AehrlError(f"{path}: not an {FORMAT} file (made by aehrl evaluate)")
        setting = by_setting.setdefault(report["setting"], {"episodes": report["episodes"], "seed": report["seed"],
                                                            "contenders": {}, "sources": []})
        if (report["episodes"], report["seed"]) != (setting["episodes"], setting["seed"]):
            raise AehrlError(f"{path}: evaluated on {report['episodes']} contexts with seed {report['seed']}, "
                             f"the others on {setting['episodes']} with seed {setting['seed']}: not the same contexts")
        for entry in report["contenders"]:
            label = entry["label"]
            identity = (entry["kind"], str(entry["source"]), entry.get("budget"), entry.get("samples"))
            sources = seen.setdefault((report["setting"], label), set())
            if identity in sources:
                raise AehrlError(f"{path}: '{label}' ({entry['source']}) appears in two reports of {report['setting']}")
            sources.add(identity)
            pooled = setting["contenders"].get(label)
            setting["contenders"][label] = {**entry, "seeds": 1} if pooled is None else _pool(pooled, entry)
        setting["sources"].append(str(path))
    return by_setting


def _pool(pooled: dict[str, Any], entry: dict[str, Any]) -> dict[str, Any]:
    """Another seed of a contender: its per-context values appended, the summary recomputed."""
    per_context = {m: list(pooled["per_context"][m]) + list(entry["per_context"][m])
                   for m in pooled["per_context"] if m in entry["per_context"]}
    return {**pooled, "per_context": per_context, "summary": summarise(per_context), "seeds": pooled["seeds"] + 1}


def _reference(contenders: dict[str, Any]) -> str | None:
    return next((name for name in contenders if name.startswith("local_search")), None)


def comparison_rows(contenders: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per contender: summary, ratio to local_search, and (for AeHRL) tests against the others."""
    ref = _reference(contenders)
    ref_aps = contenders[ref]["summary"]["aps"] if ref else None
    rows = []
    for label, entry in contenders.items():
        s = entry["summary"]
        row = {"model": label, "seeds": entry.get("seeds", 1), "aps": s["aps"], "aps_std": s["aps_std"],
               "normalised": s["normalised_mean"], "sampled": s["sampled_mean"], "sampled_std": s["sampled_std"],
               "makespan": s["makespan_mean"],
               "ms_per_plan": s["ms_per_plan"],
               "ratio_to_local_search": (s["aps"] / ref_aps) if ref_aps else None,
               "bound": s.get("bound_mean"), "ratio_to_bound": s.get("ratio_to_bound"), "tests": {}}
        m = _FAMILY.match(label)
        if m and m.group(1) == "AeHRL":
            n = m.group(2)
            for other in ("RA", "AtRL", f"HRL{n}", f"AtHRL{n}"):
                if other in contenders:
                    a, b = entry["per_context"]["expected"], contenders[other]["per_context"]["expected"]
                    t, df, p = welch(a, b)
                    test = row["tests"][other] = {"t": t, "df": df, "p": p, "stars": stars(p) if t > 0 else "",
                                                  "diff": s["aps"] - contenders[other]["summary"]["aps"]}
                    if len(a) == len(b):  # same contexts in the same order (equal seeds): also paired
                        test["p_paired"] = paired(a, b)[2]
        rows.append(row)
    order = {"AeHRL": 0, "AtHRL": 1, "HRL": 2}

    def key(row):
        m = _FAMILY.match(row["model"])
        if m:
            return (0, -int(m.group(2)), order[m.group(1)], row["model"])
        rank = {"AtRL": 1, "RA": 2}.get(row["model"].split(" ")[0], 3 if not row["model"].startswith(("greedy", "local")) else 4)
        return (rank, 0, 0, row["model"])

    return sorted(rows, key=key)


def _test_cell(row: dict[str, Any], other: str) -> str:
    test = row["tests"].get(other)
    if test is None:
        return ""
    pair = f", paired p={test['p_paired']:.2g}" if "p_paired" in test else ""
    return f"{test['diff']:+.1f} {test['stars']}".rstrip() + f" (p={test['p']:.2g}{pair})"


def mean_bound(rows: list[dict[str, Any]]) -> float | None:
    """The mean upper bound of the contexts (the same for every row that has one: same contexts)."""
    return next((r["bound"] for r in rows if r.get("bound") is not None), None)


def _cell(value: float | None, fmt: str) -> str:
    return "" if value is None else format(value, fmt)


def markdown_table(setting: str, rows: list[dict[str, Any]], episodes: int) -> str:
    tests = ["RA", "AtRL", "HRLn", "AtHRLn"]
    head = ("| model | seeds | APS ± std | ÷ bound | normalised | sampled ± std | makespan (s) | ms / plan | "
            "÷ local_search | " + " | ".join(f"vs {t}" for t in tests) + " |")
    bound = mean_bound(rows)
    about = ("no upper bound (the reports carry none)" if bound is None else
             f"upper bound on the score {bound:.1f} (mean over the contexts; ÷ bound: score / bound per "
             "context, averaged)")
    lines = [f"Setting {setting}: {episodes} evaluation contexts, greedy decoding; {about}; Welch two-sided t-tests "
             "of each AeHRL variant (difference in APS, stars: * p<0.1, ** p<0.05, *** p<0.01, **** p<0.001); "
             "paired p: a paired t-test on the same contexts, beside it, not starred.", "",
             head, "|" + "---|" * (9 + len(tests))]
    for row in rows:
        m = _FAMILY.match(row["model"])
        n = m.group(2) if m else ""
        cells = [_test_cell(row, t.replace("n", n) if t.endswith("n") else t) for t in tests]
        ratio, to_bound = _cell(row["ratio_to_local_search"], ".3f"), _cell(row.get("ratio_to_bound"), ".3f")
        lines.append(f"| {row['model']} | {row.get('seeds', 1)} | {row['aps']:.1f} ± {row['aps_std']:.1f} | "
                     f"{to_bound} | {row['normalised']:.3f} | {row['sampled']:.1f} ± {row['sampled_std']:.1f} | "
                     f"{row['makespan']:.0f} | {row['ms_per_plan']:.1f} | {ratio} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def compare(paths: Sequence[str | Path], out: str | Path) -> dict[str, dict[str, Any]]:
    """Write the comparison of every setting found in ``paths`` to ``out``; returns the rows per setting."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    by_setting = load_reports(paths)
    for setting, data in by_setting.items():
        rows = comparison_rows(data["contenders"])
        stem = out / (f"comparison-{setting}" if len(by_setting) > 1 else "comparison")
        md = markdown_table(setting, rows, data["episodes"])
        stem.with_suffix(".md").write_text(md, encoding="utf-8")
        with open(stem.with_suffix(".csv"), "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            tests = sorted({t for r in rows for t in r["tests"]})
            writer.writerow(["model", "aps", "aps_std", "normalised", "sampled", "sampled_std", "makespan",
                             "ms_per_plan", "ratio_to_local_search", "ratio_to_bound", "bound"]
                            + [f"p_vs_{t}" for t in tests]
                            + [f"stars_vs_{t}" for t in tests] + [f"p_paired_vs_{t}" for t in tests])
            for r in rows:
                writer.writerow([r["model"], r["aps"], r["aps_std"], r["normalised"], r["sampled"], r["sampled_std"],
                                 r["makespan"], r["ms_per_plan"], r["ratio_to_local_search"],
                                 r["ratio_to_bound"], r["bound"]]
                                + [r["tests"].get(t, {}).get("p", "") for t in tests]
                                + [r["tests"].get(t, {}).get("stars", "") for t in tests]
                                + [r["tests"].get(t, {}).get("p_paired", "") for t in tests])
        chart = comparison_chart(rows, stem.with_suffix(".png"), title=f"Average performance score, {setting}")
        done[setting] = {"rows": rows, "markdown": md, "chart": chart, "files": [str(stem.with_suffix(s)) for s in
                                                                                  (".md", ".csv", ".png")]}
    return done
