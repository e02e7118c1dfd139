"""The ablation table of a finished (or partly finished) sweep, per model and seed: docs/training.md's table.

For every training cell of ``SWEEP`` (the ``--out`` folder of ``aehrl sweep``, e.g. of
experiments/ablation_a.yaml): the best greedy validation score and its iteration, the mean attention
entropy of every option but the first at that validation (a fraction of ``log F``), the greedy-decoded
score on the sweep's evaluation contexts, its difference from the reference model's cell of the same seed
(paired by context: mean and standard error), and the training seconds by the trainer's clock. Then the
baselines' scores on the same contexts.

    .venv/bin/python benchmarks/ablation.py sweeps/ablation_a [--reference aehrl4]
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from aehrl_core.pictures.training import TIME_PHASES
from aehrl_core.train.checkpoint import load_history


def cell(folder: Path) -> dict | None:
    """One training cell's figures, or None while it has no evaluation."""
    if not (folder / "evaluation.json").is_file():
        return None
    contender = json.loads((folder / "evaluation.json").read_text(encoding="utf-8"))["contenders"][0]
    validations, seconds = [], 0.0
    for row in load_history(folder / "model"):
        seconds += sum(row.get(key, 0.0) for key in TIME_PHASES)
        if "val/score_mean" in row:
            lower = [v for k, v in row.items() if k.startswith("val/attention_entropy/")][1:]
            validations.append((row["val/score_mean"], row["iteration"] + 1, np.mean(lower) if lower else np.nan))
    best = max(validations, key=lambda v: v[0])
    return {"label": contender["label"], "per_context": np.array(contender["per_context"]["expected"]),
            "makespan": contender["summary"]["makespan_mean"], "val": best, "seconds": seconds}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="the sweep's --out folder")
    parser.add_argument("--reference", default="aehrl4", help="the model the others are compared with")
    args = parser.parse_args(argv)
    cells: dict[str, dict[int, dict]] = {}
    baselines = {}
    for folder in sorted((args.sweep / "cells").iterdir()):
        if (match := re.fullmatch(r"(.+)-(setting_\w+)-s(\d+)", folder.name)) is not None:
            if (figures := cell(folder)) is not None:
                cells.setdefault(match[1], {})[int(match[3])] = figures
        elif (folder / "evaluation.json").is_file():
            contender = json.loads((folder / "evaluation.json").read_text(encoding="utf-8"))["contenders"][0]
            baselines[contender["label"]] = contender["summary"]
    reference = cells.get(args.reference, {})
    print("| model | seed | best validation (iteration) | attention entropy, options 2+ | evaluation score "
          "| vs the reference, same seed | makespan (s) | training s |")
    print("|---|---|---|---|---|---|---|---|")
    for model, seeds in cells.items():
        for seed, c in sorted(seeds.items()):
            diff = ""
            if model != args.reference and seed in reference:
                d = c["per_context"] - reference[seed]["per_context"]
                diff = f"{d.mean():+.1f} ± {d.std(ddof=1) / np.sqrt(len(d)):.1f}"
            score, iteration, entropy = c["val"]
            shown = "—" if np.isnan(entropy) else f"{entropy:.3f}"  # one option: none has a predecessor
            print(f"| {c['label']} | {seed} | {score:.1f} ({iteration}) | {shown} "
                  f"| {c['per_context'].mean():.1f} | {diff} | {c['makespan']:.0f} | {c['seconds']:.0f} |")
        if len(seeds) > 1:
            means = [c["per_context"].mean() for c in seeds.values()]
            paired = [c["per_context"].mean() - reference[s]["per_context"].mean()
                      for s, c in seeds.items() if model != args.reference and s in reference]
            gap = f"{np.mean(paired):+.1f}" if paired else ""
            print(f"| {next(iter(seeds.values()))['label']} | mean | | | {np.mean(means):.1f} | {gap} | | |")
    for label, summary in baselines.items():
        print(f"| {label} | — | | | {summary['aps']:.1f} | | {summary['makespan_mean']:.0f} | |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
