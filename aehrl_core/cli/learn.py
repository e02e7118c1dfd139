"""Commands on learned policies: train, assign."""

from __future__ import annotations

import argparse

import aehrl_core as ae
from aehrl_core.cli.mission import write_plan
from aehrl_core.errors import AehrlError


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a hierarchy with PPO (MLflow-tracked, resumable)")
    p.add_argument("hierarchy", metavar="HIERARCHY", nargs="?", help="hierarchy file or name (aehrl4, hrl3, atrl, ...)")
    p.add_argument("--scenario", default="setting_a", help="scenario file or name (default: setting_a)")
    p.add_argument("--iterations", type=int, help="PPO iterations (overrides the hierarchy's trainer block)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", metavar="DIR", help="output directory (default: runs/<model>-<setting>-s<seed>)")
    p.add_argument("--tracking-uri", help="MLflow store (default: sqlite:///mlflow.db here)")
    p.add_argument("--no-tracking", action="store_true", help="do not log to MLflow")
    p.add_argument("--device", default="cpu", help="cpu or cuda[:N]")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a trainer setting, e.g. --set lr=1e-3 --set baseline=value (repeatable)")
    p.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last checkpoint")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_train)

    p = sub.add_parser("assign", help="a plan for a context from a trained checkpoint")
    p.add_argument("checkpoint", metavar="CHECKPOINT", help="a directory written by aehrl train")
    p.add_argument("context", metavar="CONTEXT")
    p.add_argument("--out", metavar="PLAN", help="write the plan here (.json or .yaml); default: stdout")
    p.add_argument("--samples", type=int, default=1, help="best of N plans (greedy included); default 1 = greedy")
    p.add_argument("--seed", type=int, default=0, help="sampling seed when --samples > 1")
    p.add_argument("--scenario", help="scenario to score samples with (default: the checkpoint's)")
    p.set_defaults(handler=cmd_assign)


def cmd_train(args: argparse.Namespace) -> int:
    from aehrl_core.train.run import parse_overrides

    if args.resume and args.hierarchy:
        raise AehrlError("--resume continues a run with its own hierarchy: drop HIERARCHY")
    if args.iterations is not None and args.iterations < 1:
        raise AehrlError("--iterations must be at least 1")
    result = ae.train_model(args.hierarchy, args.scenario, iterations=args.iterations, seed=args.seed, out=args.out,
                      tracking_uri=args.tracking_uri, tracking=not args.no_tracking, device=args.device,
                      overrides=parse_overrides(args.set), resume=args.resume, progress=not args.quiet)
    best = result.best.get("val/score_mean")
    print(f"trained {result.iterations} iterations -> {result.out}"
          + (f"  (best validation score {best:.1f} at iteration {result.best['iteration']})" if best is not None else "")
          + (f"  MLflow run {result.run_id}" if result.run_id else ""))
    return 0


def cmd_assign(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise AehrlError("--samples must be at least 1")
    policy = ae.load_policy(args.checkpoint, scenario=args.scenario)
    plan = policy.assign(args.context, samples=args.samples, seed=args.seed)
    return write_plan(plan, args.out, policy.name)
