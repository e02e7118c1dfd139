"""``aehrl sweep``: the paper's grid (or any sweep file) as Ray tasks; see docs/scaling.md."""

from __future__ import annotations

import argparse


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="train and evaluate a grid of models on Ray (resumable), one MLflow store, "
                                     "a comparison per setting")
    p.add_argument("sweep", metavar="SWEEP.yaml", help="a sweep file, e.g. experiments/paper.yaml")
    p.add_argument("--address", metavar="ADDR",
                   help="join this Ray cluster (HOST:PORT or 'auto'); default: start a local Ray on this "
                        "machine's cores")
    p.add_argument("--max-concurrent", type=int, metavar="N",
                   help="cells running at once (default: the cluster's CPUs)")
    p.add_argument("--tracking-uri", metavar="URI",
                   help="MLflow store (default sqlite:///mlflow.db here, written through a tracking server the sweep "
                        "starts on 127.0.0.1); on a cluster http://HOST:PORT")
    p.add_argument("--out", metavar="DIR", help="output folder (default: the sweep file's out:, else sweeps/<name>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    from aehrl_core.sweep import sweep  # defers scipy (the cells evaluate) and ray: aehrl --help stays fast

    result = sweep(args.sweep, address=args.address, max_concurrent=args.max_concurrent,
                   tracking_uri=args.tracking_uri, out=args.out, progress=not args.quiet)
    counts: dict[str, int] = {}
    for outcome in result.cells.values():
        counts[outcome.status] = counts.get(outcome.status, 0) + 1
    told = ", ".join(f"{n} {status}" for status, n in counts.items())
    print(f"sweep {result.name}: {len(result.cells)} cells ({told}) in {result.seconds:.0f} s -> {result.out}")
    for setting, files in result.comparisons.items():
        print(f"{setting}: {files[0]}")
    for outcome in result.failed:
        print(f"FAILED {outcome.cell}: {outcome.error}")
    return 1 if result.failed else 0
