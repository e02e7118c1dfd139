"""``aehrl compare``: the paper's comparison (Fig. 4) from evaluation reports of one setting.

Each AeHRL variant is tested against its HRL and AtHRL ablations (same number of options) and
against the baselines RA and AtRL. Where a contender has several training seeds the seed is the unit:
Welch's test on the per-seed mean APS, a two-level bootstrap interval of the difference (seeds and
the contexts they share; ``stats.RESAMPLES`` resamples, a ``stats.LEVEL`` interval) and Holm's
correction over the setting's AeHRL comparisons; a baseline (not trained, one report) is a constant there. Welch's and a
paired t-test on the per-context expected scores stay beside them. Stars (the paper's) follow the
Holm-corrected seed-level p where the seeds allow a test, the per-context Welch p otherwise, and only
when AeHRL is ahead. Non-learning references (greedy, local_search) are extra rows with every
model's ratio to local_search, and every row has its mean ratio to the scenario's upper bound on
each context's score (where the reports carry one). Output: ``comparison.md``, ``comparison.csv``,
``comparison.png`` and ``pareto.png`` (APS against planning time, a model's seeds one point; with several
settings each file's name ends in ``-<setting>``).
"""

from __future__ import annotations

import csv
import json
import math
import re
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aehrl_core.errors import AehrlError
from aehrl_core.evaluate.report import FORMAT, summarise
from aehrl_core.evaluate.stats import (LEVEL, RESAMPLES, bootstrap_difference, holm, paired, seed_means,
                                       seed_stds, seed_welch, stars, welch)
from aehrl_core.pictures.comparison import comparison_chart, pareto, search_budget

_FAMILY = re.compile(r"^(AeHRL|AtHRL|HRL)(\d+)$")


def load_reports(paths: Sequence[str | Path]) -> dict[str, dict[str, Any]]:
    """Contenders per setting from evaluation reports; one model in several reports is pooled as seeds.

    Reports of one setting must share their contexts (episodes and evaluation seed). A label found in
    several of them (one report per seed, as ``aehrl sweep`` writes them) becomes one contender: the
    per-context arrays concatenated, the summary recomputed, ``seeds`` counted, and each seed's expected
    scores kept in ``per_seed`` (for the seed-level tests). The same contender twice (same kind, source,
    budget and samples: a duplicate, not a seed) is an error.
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
            setting["contenders"][label] = ({**entry, "seeds": 1, "per_seed": [list(entry["per_context"]["expected"])]}
                                            if pooled is None else _pool(pooled, entry))
        setting["sources"].append(str(path))
    return by_setting


def _pool(pooled: dict[str, Any], entry: dict[str, Any]) -> dict[str, Any]:
    """Another seed of a contender: its per-context values appended, the summary recomputed."""
    per_context = {m: list(pooled["per_context"][m]) + list(entry["per_context"][m])
                   for m in pooled["per_context"] if m in entry["per_context"]}
    return {**pooled, "per_context": per_context, "summary": summarise(per_context), "seeds": pooled["seeds"] + 1,
            "per_seed": pooled["per_seed"] + [list(entry["per_context"]["expected"])]}


def _reference(contenders: dict[str, Any]) -> str | None:
    """The local search every row is divided by: the one with the largest budget (``local_search@8000``
    before ``local_search@500``; a plain ``local_search`` runs the scenario's default, the paper's budget)."""
    searches = [name for name in contenders if name.startswith("local_search")]
    return max(searches, key=lambda name: search_budget(name) or math.inf, default=None)


def _per_seed(entry: dict[str, Any]) -> list[list[float]]:
    """A contender's expected scores per training seed (one seed where it was not pooled)."""
    return entry.get("per_seed") or [entry["per_context"]["expected"]]


def _seed_level(test: dict[str, Any], a: dict[str, Any], b: dict[str, Any], rng: np.random.Generator,
                resamples: int, level: float) -> None:
    """Add the seed-level test of ``a`` against ``b`` to ``test`` (nothing where a side has one seed)."""
    a_seeds, b_seeds = _per_seed(a), _per_seed(b)
    test["seeds"] = (len(a_seeds), len(b_seeds))
    result = seed_welch(a_seeds, b_seeds, b_fixed=b.get("kind") == "baseline")
    if result is None:
        return
    test["seed_t"], test["seed_df"], test["seed_p"] = result
    test["seed_diff"] = float(np.mean(seed_means(a_seeds)) - np.mean(seed_means(b_seeds)))
    test["ci"] = bootstrap_difference(a_seeds, b_seeds, rng=rng, resamples=resamples, level=level)


def _steadiness(test: dict[str, Any], a: dict[str, Any], b: dict[str, Any], rng: np.random.Generator,
                resamples: int, level: float) -> None:
    """Add ``test["std"]``: ``a``'s APS deviation over the contexts against ``b``'s, the seed as the unit (the
    paper's "steadier than AtRL"): Welch's test on the per-seed standard deviations and the bootstrap interval of
    their difference. Nothing where a side has one seed."""
    a_seeds, b_seeds = _per_seed(a), _per_seed(b)
    if len(a_seeds) < 2 or len(b_seeds) < 2:
        return
    a_std, b_std = seed_stds(a_seeds), seed_stds(b_seeds)
    t, df, p = welch(a_std, b_std)
    test["std"] = {"diff": float(np.mean(a_std) - np.mean(b_std)), "t": t, "df": df, "p": p,
                   "ci": bootstrap_difference(a_seeds, b_seeds, rng=rng, resamples=resamples, level=level,
                                              statistic="std"), "seeds": (len(a_seeds), len(b_seeds))}


def comparison_rows(contenders: dict[str, Any], *, seed: int = 0, resamples: int = RESAMPLES,
                    level: float = LEVEL) -> list[dict[str, Any]]:
    """One row per contender: summary, ratio to local_search, and (for AeHRL) tests against the others.

    ``seed`` seeds the bootstrap: each comparison draws from its own generator, keyed by the two labels,
    so an interval does not depend on which other contenders are in the table.
    """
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
                    rng = np.random.default_rng([seed, zlib.crc32(f"{label} vs {other}".encode())])
                    _seed_level(test, entry, contenders[other], rng, resamples, level)
                    if other == "AtRL":
                        _steadiness(test, entry, contenders[other], rng, resamples, level)
        rows.append(row)
    family = [test for row in rows for test in row["tests"].values() if "seed_p" in test]
    for test, p_holm in zip(family, holm([test["seed_p"] for test in family])):
        test["p_holm"] = p_holm
        test["stars"] = stars(p_holm) if test["seed_t"] > 0 else ""
    steady = [test["std"] for row in rows for test in row["tests"].values() if "std" in test]
    for test, p_holm in zip(steady, holm([test["p"] for test in steady])):
        test["p_holm"] = p_holm
    order = {"AeHRL": 0, "AtHRL": 1, "HRL": 2}

    def key(row):
        m = _FAMILY.match(row["model"])
        if m:
            return (0, -int(m.group(2)), order[m.group(1)], row["model"])
        rank = {"AtRL": 1, "RA": 2}.get(row["model"].split(" ")[0],
                                        4 if row["model"].startswith(("greedy", "local")) else 3)
        return (rank, 0, 0, row["model"])

    return sorted(rows, key=key)


#: the seed-level cell where a side has a single training seed (no test, no p-value)
ONE_SEED = "1 seed: seed-level test not possible"


def _seed_cell(row: dict[str, Any], other: str) -> str:
    test = row["tests"].get(other)
    if test is None:
        return ""
    if "seed_p" not in test:
        return ONE_SEED
    (low, high), (n_a, n_b) = test["ci"], test["seeds"]
    return (f"{test['seed_diff']:+.1f} {test['stars']}".rstrip() + f" [{low:+.1f}, {high:+.1f}] "
            f"(Holm p={test['p_holm']:.2g}, p={test['seed_p']:.2g}; {n_a} vs {n_b} seeds)")


def _context_cell(row: dict[str, Any], other: str) -> str:
    test = row["tests"].get(other)
    if test is None:
        return ""
    pair = f", paired p={test['p_paired']:.2g}" if "p_paired" in test else ""
    marks = "" if "p_holm" in test else test["stars"]  # the stars belong to the seed-level test where there is one
    return f"{test['diff']:+.1f} {marks}".rstrip() + f" (p={test['p']:.2g}{pair})"


def mean_bound(rows: list[dict[str, Any]]) -> float | None:
    """The mean upper bound of the contexts (the same for every row that has one: same contexts)."""
    return next((r["bound"] for r in rows if r.get("bound") is not None), None)


def _cell(value: float | None, fmt: str) -> str:
    return "" if value is None else format(value, fmt)


def _rival(name: str, n: str) -> str:
    """A rival as the table names it (``HRLn``, ``AtHRLn``, ``AtRL``), for the AeHRL model of ``n`` options."""
    return name[:-1] + n if name.endswith("n") else name


def markdown_table(setting: str, rows: list[dict[str, Any]], episodes: int, *, resamples: int = RESAMPLES,
                   level: float = LEVEL) -> str:
    tests = ["RA", "AtRL", "HRLn", "AtHRLn"]
    head = ("| model | seeds | APS ± std | ÷ bound | normalised | sampled ± std | makespan (s) | ms / plan | "
            "÷ local_search | " + " | ".join(f"vs {t} (seeds)" for t in tests) + " | "
            + " | ".join(f"vs {t} (contexts)" for t in tests) + " |")
    bound = mean_bound(rows)
    about = ("no upper bound (the reports carry none)" if bound is None else
             f"upper bound on the score {bound:.1f} (mean over the contexts; ÷ bound: score / bound per "
             "context, averaged)")
    lines = [f"Setting {setting}: {episodes} evaluation contexts, greedy decoding; {about}; each AeHRL variant "
             "against its rivals, difference in APS (stars: * p<0.1, ** p<0.05, *** p<0.01, **** p<0.001, only "
             "where AeHRL is ahead). (seeds): the training seed is the unit: Welch's two-sided t-test on the "
             "per-seed mean APS (against a baseline, which is not trained, the one-sample t-test), "
             f"[low, high] its {level:.0%} two-level bootstrap interval ({resamples} resamples of the contexts, "
             "shared by every seed, and of each side's seeds), Holm p corrected over this table's AeHRL "
             "comparisons; the stars follow Holm p. (contexts): Welch's two-sided t-test on the per-context "
             "scores of all seeds, and paired p, a paired t-test on the same contexts; secondary, starred only "
             "where no seed-level test is possible.", "",
             head, "|" + "---|" * (9 + 2 * len(tests))]
    for row in rows:
        m = _FAMILY.match(row["model"])
        n = m.group(2) if m else ""
        others = [_rival(t, n) for t in tests]
        cells = [_seed_cell(row, t) for t in others] + [_context_cell(row, t) for t in others]
        ratio, to_bound = _cell(row["ratio_to_local_search"], ".3f"), _cell(row.get("ratio_to_bound"), ".3f")
        lines.append(f"| {row['model']} | {row.get('seeds', 1)} | {row['aps']:.1f} ± {row['aps_std']:.1f} | "
                     f"{to_bound} | {row['normalised']:.3f} | {row['sampled']:.1f} ± {row['sampled_std']:.1f} | "
                     f"{row['makespan']:.0f} | {row['ms_per_plan']:.1f} | {ratio} | " + " | ".join(cells) + " |")
    steady = [(row["model"], row["tests"]["AtRL"]["std"]) for row in rows if "std" in row["tests"].get("AtRL", {})]
    if steady:
        lines += ["", "Steadiness against AtRL (the paper: AeHRL's APS deviates less): the difference of the mean "
                  "over seeds of each seed's standard deviation of the scores over the contexts (negative: AeHRL "
                  f"steadier), Welch's test on the per-seed deviations, its {level:.0%} two-level bootstrap "
                  "interval, Holm p over these rows.", ""]
        lines += [f"- {model} vs AtRL: {t['diff']:+.1f} [{t['ci'][0]:+.1f}, {t['ci'][1]:+.1f}] (Holm p="
                  f"{t['p_holm']:.2g}, p={t['p']:.2g}; {t['seeds'][0]} vs {t['seeds'][1]} seeds)"
                  for model, t in steady]
    if claims := verdicts(rows):
        lines += ["", "The paper's claims, the training seed as the unit (holds: ahead with Holm p below the level "
                  "the paper claims; does not hold: behind, the interval excluding 0; else not separable at this "
                  "budget):", "", *claims]
    return "\n".join(lines) + "\n"


#: the paper's claims about AeHRL (Fig. 4, Sec. IV-C): (rival, the claim, the level it claims, the statistic);
#: "steadier" has no level in the paper, so the usual 0.05
CLAIMS = (("RA", "above {rival}", 0.001, "mean"), ("AtRL", "above {rival}", 0.01, "mean"),
          ("HRLn", "above its ablation {rival}", 0.01, "mean"),
          ("AtRL", "steadier than {rival} (a smaller APS deviation)", 0.05, "std"))


def verdicts(rows: list[dict[str, Any]]) -> list[str]:
    """One line per AeHRL model and claim of the paper, decided by the seed-level test.

    ``holds``: ahead in the claimed direction with Holm p below the level the paper claims; ``does not hold``:
    the other way, its interval excluding 0; ``not separable at this budget``: neither. Without seed-level
    tests (one seed a side) there is no verdict.
    """
    lines = []
    for row in rows:
        m = _FAMILY.match(row["model"])
        if not m or m.group(1) != "AeHRL":
            continue
        for rival, claim, level, statistic in CLAIMS:
            rival = _rival(rival, m.group(2))
            test = row["tests"].get(rival, {})
            if statistic == "std":
                test = test.get("std", {})
            if "ci" not in test:
                continue
            diff = test["diff"] if statistic == "std" else test["seed_diff"]
            ahead = diff < 0 if statistic == "std" else diff > 0
            low, high = test["ci"]
            if ahead and test["p_holm"] < level:
                verdict = "holds"
            elif not ahead and (high < 0 or low > 0):
                verdict = "does not hold"
            else:
                verdict = "not separable at this budget"
            unit = "APS deviation" if statistic == "std" else "APS"
            lines.append(f"- {row['model']} {claim.format(rival=rival)}: **{verdict}** (Δ {unit} {diff:+.1f} "
                         f"[{low:+.1f}, {high:+.1f}], Holm p={test['p_holm']:.2g}; the paper claims p<{level:g})")
    return lines


#: the CSV's seed-level columns (blank where a side has one seed): difference, p, Holm p, interval
_SEED_COLUMNS = ("seed_diff", "seed_p", "p_holm", "ci_low", "ci_high")
#: the CSV's steadiness columns against AtRL (``std_<column>_vs_AtRL``; blank without a seed-level test)
_STD_COLUMNS = ("diff", "p", "p_holm", "ci_low", "ci_high")


def _seed_value(test: dict[str, Any], column: str) -> Any:
    if "ci" in test and column in ("ci_low", "ci_high"):
        return test["ci"][column == "ci_high"]
    return test.get(column, "")


def compare(paths: Sequence[str | Path], out: str | Path, *, seed: int = 0, resamples: int = RESAMPLES,
            level: float = LEVEL) -> dict[str, dict[str, Any]]:
    """Write the comparison of every setting found in ``paths`` to ``out``; returns the rows per setting.

    ``seed`` seeds the seed-level bootstrap; ``resamples`` and ``level`` size it and its interval.
    """
    by_setting = load_reports(paths)  # every report read before anything is written
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    for setting, data in by_setting.items():
        rows = comparison_rows(data["contenders"], seed=seed, resamples=resamples, level=level)
        tail = f"-{setting}" if len(by_setting) > 1 else ""
        stem, front = out / f"comparison{tail}", out / f"pareto{tail}.png"
        md = markdown_table(setting, rows, data["episodes"], resamples=resamples, level=level)
        stem.with_suffix(".md").write_text(md, encoding="utf-8")
        with open(stem.with_suffix(".csv"), "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            tests = sorted({t for r in rows for t in r["tests"]})
            writer.writerow(["model", "aps", "aps_std", "normalised", "sampled", "sampled_std", "makespan",
                             "ms_per_plan", "ratio_to_local_search", "ratio_to_bound", "bound"]
                            + [f"p_vs_{t}" for t in tests]
                            + [f"stars_vs_{t}" for t in tests] + [f"p_paired_vs_{t}" for t in tests] + ["seeds"]
                            + [f"{c}_vs_{t}" for c in _SEED_COLUMNS for t in tests]
                            + [f"std_{c}_vs_AtRL" for c in _STD_COLUMNS])
            for r in rows:
                writer.writerow([r["model"], r["aps"], r["aps_std"], r["normalised"], r["sampled"], r["sampled_std"],
                                 r["makespan"], r["ms_per_plan"], r["ratio_to_local_search"],
                                 r["ratio_to_bound"], r["bound"]]
                                + [r["tests"].get(t, {}).get("p", "") for t in tests]
                                + [r["tests"].get(t, {}).get("stars", "") for t in tests]
                                + [r["tests"].get(t, {}).get("p_paired", "") for t in tests] + [r["seeds"]]
                                + [_seed_value(r["tests"].get(t, {}), c) for c in _SEED_COLUMNS for t in tests]
                                + [_seed_value(r["tests"].get("AtRL", {}).get("std", {}), c) for c in _STD_COLUMNS])
        chart = comparison_chart(rows, stem.with_suffix(".png"), title=f"Average performance score, {setting}")
        pareto({"scenario": setting, "contenders": list(data["contenders"].values())}, front,
               title=f"{setting}: score against planning time")
        done[setting] = {"rows": rows, "markdown": md, "chart": chart,
                         "files": [str(stem.with_suffix(s)) for s in (".md", ".csv", ".png")] + [str(front)]}
    return done
