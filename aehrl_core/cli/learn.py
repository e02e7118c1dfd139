"""Commands on learned policies: train, assign."""

from __future__ import annotations

import argparse
import sys

import aehrl_core as ae
from aehrl_core.cli.mission import write_plan
from aehrl_core.cli.paths import writable
from aehrl_core.errors import AehrlError, ArgumentError
from aehrl_core.planning.decoding import ALWAYS_BEST, Decoding
from aehrl_core.tracking import check_reachable, resolve_uri


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a hierarchy with PPO (MLflow-tracked, resumable)",
                       epilog="examples:\n  aehrl train wp1   # the lead planner: whole-plan options on greedy's "
                              "plan, about 17 min\n"
                              "  aehrl train aehrl4 --scenario setting_a --iterations 200\n"
                              "  aehrl train --resume runs/wp1-setting_a-s0\n"
                              "  aehrl train aehrl4 --scenario setting_b --init runs/aehrl4-setting_a-s0")
    p.add_argument("hierarchy", metavar="HIERARCHY", nargs="?",
                   help="hierarchy file or name (wp1, aehrl4, hrl3, atrl, ...)")
    p.add_argument("--scenario", default="setting_a", help="scenario file or name (default: setting_a)")
    p.add_argument("--iterations", type=int, help="PPO iterations (overrides the hierarchy's trainer block)")
    p.add_argument("--seed", type=int, default=0, help="run seed: contexts, sampling and shuffles all derive from it")
    p.add_argument("--out", metavar="DIR",
                   help="output directory (default: runs/<model in lower case>-<setting>-s<seed>)")
    p.add_argument("--tracking-uri", help="MLflow store (default: sqlite:///mlflow.db here)")
    p.add_argument("--no-tracking", action="store_true", help="do not log to MLflow")
    p.add_argument("--device", default="cpu", help="cpu, cuda or cuda:N")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a trainer setting, e.g. --set lr=1e-3 --set baseline=value (repeatable)")
    p.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last checkpoint")
    p.add_argument("--init", metavar="RUN", help="a new run that starts from the best weights of RUN (a fine-tune, "
                                                 "e.g. on another setting); the hierarchy must build RUN's network")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_train)

    p = sub.add_parser("assign", help="a plan for a context from a trained checkpoint or a shipped planner",
                       epilog="examples:\n  aehrl assign wp1 contexts/000.context.json   # the planner the scenario "
                              "plugin ships (aehrl plugins)\n"
                              "  aehrl assign runs/aehrl4-setting_a-s0 contexts/000.context.json --out plan.yaml\n"
                              "  aehrl assign runs/aehrl4-setting_a-s0 contexts/000.context.json "
                              "--augment 8 --samples 4 --polish 1000")
    p.add_argument("checkpoint", metavar="CHECKPOINT",
                   help="a directory written by aehrl train, a planner a plugin ships (wp1; a directory of that "
                        "name wins), or an MLflow model URI (runs:/<run id>/model)")
    p.add_argument("context", metavar="CONTEXT", help="context file (.json or .yaml)")
    p.add_argument("--out", metavar="PLAN", help="write the plan here (.json or .yaml); default: stdout")
    p.add_argument("--augment", type=int, default=1, metavar="K",
                   help="decode K copies: the square's 8 symmetries about the base, then entity-order "
                        "permutations; the best by the simulator wins; 1 = the context only")
    p.add_argument("--no-symmetries", action="store_true",
                   help="augment with entity-order permutations only (for a non-square area or an off-centre base)")
    p.add_argument("--samples", type=int, default=1, help="best of N plans per copy (greedy included); 1 = greedy")
    p.add_argument("--polish", type=int, default=0, metavar="CALLS",
                   help="then local search from the best plan for CALLS simulations; 0 = none")
    p.add_argument("--passes", type=int, metavar="K",
                   help="a model with a reference plan (docs/model.md, 6.7): decode K times, each pass against the best plan "
                        "so far (default: its hierarchy's passes)")
    p.add_argument("--best", action="store_true", help=argparse.SUPPRESS)  # always on now: refused with one line
    p.add_argument("--search", type=int, default=0, metavar="CALLS",
                   help="a whole-plan model: instead of decoding, CALLS simulations of the search its policy guides "
                        "(docs/training.md, \"Search that the policy guides\"); 0 = none")
    p.add_argument("--seed", type=int, default=0, help="seed of sampling, permutations and polish")
    p.add_argument("--scenario", help="scenario to score samples with (default: the checkpoint's)")
    p.add_argument("--tracking-uri", help="MLflow store of a runs:/ or models:/ CHECKPOINT "
                                          "(default: $MLFLOW_TRACKING_URI, else sqlite:///mlflow.db here)")
    p.set_defaults(handler=cmd_assign)


def cmd_train(args: argparse.Namespace) -> int:
    from aehrl_core.train.run import parse_overrides  # defers torch (train.run imports it): aehrl --help stays fast

    if args.resume and args.hierarchy:
        raise AehrlError("--resume continues a run with its own hierarchy: drop HIERARCHY")
    if args.resume and args.init:
        raise AehrlError("--resume continues a run, --init starts one: not both")
    if args.iterations is not None and args.iterations < 1:
        raise AehrlError("--iterations must be at least 1")
    if args.seed < 0:
        raise AehrlError(f"--seed must be non-negative, got {args.seed}")
    check_device(args.device)
    if args.out:
        writable(args.out, directory=True)
    if not args.no_tracking:  # before any work: MLflow's client would retry an unreachable server for minutes
        check_reachable(resolve_uri(args.tracking_uri))
    result = ae.train_model(args.hierarchy, args.scenario, iterations=args.iterations, seed=args.seed, out=args.out,
                      tracking_uri=args.tracking_uri, tracking=not args.no_tracking, device=args.device,
                      overrides=parse_overrides(args.set), resume=args.resume, init=args.init,
                      progress=not args.quiet)
    best = result.best.get("val/score_mean")
    print(f"trained {result.iterations} iterations -> {result.out}"
          + (f"  (best validation score {best:.1f} at iteration {result.best['iteration']})" if best is not None else "")
          + (f"  MLflow run {result.run_id}" if result.run_id else ""))
    return 0


def cmd_assign(args: argparse.Namespace) -> int:
    for flag, value, least in (("--augment", args.augment, 1), ("--samples", args.samples, 1),
                               ("--polish", args.polish, 0), ("--seed", args.seed, 0), ("--passes", args.passes, 1),
                               ("--search", args.search, 0)):
        if value is not None and value < least:
            raise AehrlError(f"{flag} must be {'non-negative' if least == 0 else 'at least 1'}, got {value}")
    if args.best:
        raise ArgumentError(f"--best {ALWAYS_BEST}; drop it")
    if args.out:
        writable(args.out)
    decoding = Decoding(augment=args.augment, samples=args.samples, polish=args.polish, passes=args.passes,
                        search=args.search, symmetries=not args.no_symmetries)
    policy = ae.load_policy(args.checkpoint, scenario=args.scenario, tracking_uri=args.tracking_uri)
    (plan,), trace = policy.assign_with_trace([ae.load_context(args.context, scenario=policy.scenario)], decoding,
                                              seed=args.seed)
    if trace is not None and args.search:  # the search's progress, on stderr: stdout may be the plan
        print(f"search@{args.search}: start {trace[0].start:.1f}; after each proposal "
              + ", ".join(f"{s:.1f}" for s in trace[0].after_proposal), file=sys.stderr)
    elif trace is not None:  # each pass's score, and which plan is written
        print(_passes_line(trace[0], policy.policy.config.reference), file=sys.stderr)
    return write_plan(plan, args.out, policy.name)


def _passes_line(trace, reference: str) -> str:
    """One line of a :class:`~aehrl_core.planning.assign.PassTrace`: the reference's score and each pass's; where the
    reference scores more, that its plan is the one written."""
    line = f"{reference} (reference): {trace.reference:.1f}; " + "; ".join(
        f"pass {n}: {s:.1f}" for n, s in enumerate(trace.passes, 1))
    if trace.fallback:
        line += (f"; the reference's plan scores more than the model's ({trace.reference:.1f} > "
                 f"{trace.decoded.score:.1f}): the plan written is {reference}'s")
    return line


def check_device(value: str) -> None:
    """``--device``: a torch device this machine has (cpu, cuda, cuda:N, mps), or one line saying why not."""
    import torch

    try:
        device = torch.device(value)
    except (RuntimeError, ValueError):
        raise ArgumentError(f"--device {value}: not a device (cpu, cuda or cuda:N)") from None
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise ArgumentError(f"--device {value}: no CUDA device here (torch {torch.__version__}); use --device cpu")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ArgumentError(f"--device {value}: this machine has {torch.cuda.device_count()} CUDA device(s)")
    elif device.type == "mps":
        if not torch.backends.mps.is_available():
            raise ArgumentError(f"--device {value}: MPS is not available here; use --device cpu")
    elif device.type != "cpu":
        raise ArgumentError(f"--device {value}: only cpu, cuda[:N] and mps are supported")
