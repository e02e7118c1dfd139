"""Commands of the paper's experiment: evaluate, compare."""

from __future__ import annotations

import argparse
import json
import sys
import urllib.parse

from aehrl_core.cli.paths import writable
from aehrl_core.errors import AehrlError
from aehrl_core.signals import interrupt_on_sigterm
from aehrl_core.tracking import (EXPERIMENT, TAG_KIND, Tracker, check_reachable, resolve_uri, start_server,
                                 stop_server)


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate checkpoints and baselines on the same unseen contexts")
    p.add_argument("contenders", nargs="+", metavar="MODEL_OR_BASELINE",
                   help="checkpoint directories (aehrl train --out), each optionally with test-time settings "
                        "RUN+augK+samplesN+polishCALLS (K copies of each context, N plans per copy, local search "
                        "from the best for CALLS simulations), or baselines: random, greedy, local_search[@BUDGET]")
    p.add_argument("--scenario", default="setting_a", help="scenario file or name")
    p.add_argument("--episodes", type=int, default=500, help="evaluation contexts")
    p.add_argument("--seed", type=int, default=0, help="evaluation stream seed")
    p.add_argument("--samples", type=int, default=1, help="also report best-of-N sampling for learned models")
    p.add_argument("--out", metavar="FILE", help="report file (default: evaluations/<setting>-seed<S>-n<N>.json)")
    p.add_argument("--workers", type=int, help="processes for search baselines (default: 2)")
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")
    p.add_argument("--tracking-uri", help="MLflow store (default: sqlite:///mlflow.db here)")
    p.add_argument("--no-tracking", action="store_true", help="do not log to MLflow")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_evaluate)

    p = sub.add_parser("compare", help="the paper's comparison table, CSV and bar chart from evaluation reports")
    p.add_argument("reports", nargs="+", metavar="EVALUATION", help="report files written by aehrl evaluate")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the table, CSV and chart")
    p.add_argument("--seed", type=int, default=0, help="seed of the seed-level bootstrap intervals (default: 0)")
    p.set_defaults(handler=cmd_compare)
    add_ui(sub)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from aehrl_core.evaluate.runner import evaluate  # defers scipy (evaluate.stats): aehrl --help stays fast

    if args.samples < 1:
        raise AehrlError("--samples must be at least 1")
    if args.episodes < 1 or args.seed < 0:
        raise AehrlError("--episodes must be at least 1 and --seed non-negative")
    if args.out:
        writable(args.out)
    if not args.no_tracking:  # before the evaluation (minutes of local search), not after it
        check_reachable(resolve_uri(args.tracking_uri))
    report = evaluate(args.contenders, args.scenario, episodes=args.episodes, seed=args.seed, samples=args.samples,
                      out=args.out, workers=args.workers, tracking=not args.no_tracking,
                      tracking_uri=args.tracking_uri, progress=not args.quiet)
    if args.json:
        json.dump({c["label"]: c["summary"] for c in report["contenders"]}, sys.stdout, indent=1)
        print()
        return 0
    print(f"{report['setting']}: {report['episodes']} evaluation contexts (seed {report['seed']}) -> {report['path']}")
    print(f"{'model':<26}{'APS':>9}{'std':>8}{'÷bound':>8}{'norm.':>8}{'sampled':>9}{'std':>8}{'makespan':>10}"
          f"{'ms/plan':>9}")
    for c in report["contenders"]:
        s = c["summary"]
        to_bound = f"{s['ratio_to_bound']:>8.3f}" if "ratio_to_bound" in s else f"{'':>8}"
        print(f"{c['label']:<26}{s['aps']:>9.1f}{s['aps_std']:>8.1f}{to_bound}{s['normalised_mean']:>8.3f}"
              f"{s['sampled_mean']:>9.1f}{s['sampled_std']:>8.1f}{s['makespan_mean']:>10.0f}{s['ms_per_plan']:>9.1f}")
    bound = next((c["summary"]["bound_mean"] for c in report["contenders"] if "bound_mean" in c["summary"]), None)
    print("upper bound: none (the scenario has no upper_bound hook)" if bound is None
          else f"upper bound on the score, mean over the contexts: {bound:.1f}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from aehrl_core.evaluate.compare import compare  # defers scipy (evaluate.stats): aehrl --help stays fast

    if args.seed < 0:
        raise AehrlError("--seed must be non-negative")
    done = compare(args.reports, writable(args.out, directory=True), seed=args.seed)
    for setting, data in done.items():
        print(data["markdown"])
        print(f"wrote {', '.join(data['files'])}")
    return 0


def add_ui(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ui", help="start the MLflow UI on 127.0.0.1 for this project's store; "
                                       "prints the page of its experiment's runs and the chart view of "
                                       "its evaluations")
    p.add_argument("--tracking-uri", help="store to show (default: sqlite:///mlflow.db here)")
    p.add_argument("--port", type=int, default=5000, help="port on 127.0.0.1")
    p.set_defaults(handler=cmd_ui)


def runs_url(server: str, experiment_id: str) -> str:
    """The page of an experiment's runs in MLflow's UI (its home page is a GenAI welcome page, a click away)."""
    return f"{server}/#/experiments/{experiment_id}/runs"


#: the runs the chart view shows: the evaluation runs, one per contender (training runs have no ``eval/*``)
EVALUATION_RUNS = f"tags.{TAG_KIND} = 'evaluation'"


def charts_url(server: str, experiment_id: str) -> str:
    """The chart view of an experiment's evaluation runs: a bar chart per ``eval/*`` metric, ``eval/aps`` first,
    a bar per contender, best first. The UI keeps its view in the page's query (``compareRunsMode``,
    ``searchFilter``, ``orderByKey``, ``orderByAsc``)."""
    query = urllib.parse.urlencode({"compareRunsMode": "CHART", "searchFilter": EVALUATION_RUNS,
                                    "orderByKey": "metrics.`eval/aps`", "orderByAsc": "false"},
                                   quote_via=urllib.parse.quote)
    return f"{runs_url(server, experiment_id)}?{query}"


def cmd_ui(args: argparse.Namespace) -> int:
    uri = resolve_uri(args.tracking_uri)
    if uri.startswith("http"):
        raise AehrlError(f"{uri} is a server already: open it in a browser")
    experiment = Tracker(uri).experiment_id  # made (and tagged for model training) when the store has none yet
    proc, server = start_server(uri, port=args.port)
    print(f"MLflow UI for {uri}: the runs of experiment '{EXPERIMENT}' at {runs_url(server, experiment)}  "
          "(Ctrl-C stops it)")
    print(f"eval/aps of every evaluated contender, side by side: {charts_url(server, experiment)}", flush=True)
    # the server has its own session: SIGTERM must stop it too, not leave it running without us
    with interrupt_on_sigterm():
        try:
            proc.wait()
        except KeyboardInterrupt:
            pass
        finally:
            stop_server(proc)
    return 0
