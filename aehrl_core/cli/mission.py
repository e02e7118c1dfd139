"""Commands on missions: plugins, validate, generate, simulate, baseline."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import yaml

import aehrl_core as ae
from aehrl_core.cli.paths import writable
from aehrl_core.errors import AehrlError, ConfigError
from aehrl_core.evaluate.bound import upper_bound
from aehrl_core.planning.planners import describe, planner
from aehrl_core.plugins import default_plugins
from aehrl_core.signals import raise_dropped_interrupt
from aehrl_core.validate import validate_file


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plugins", help="list installed plugins, their versions and parts (shipped planners with "
                                       "their provenance)")
    p.set_defaults(handler=cmd_plugins)

    p = sub.add_parser("validate", help="check YAML/JSON files (scenario, context, plan, hierarchy, ...)",
                       epilog="example:\n  aehrl validate hierarchies/aehrl4.yaml scenarios/setting_a.yaml")
    p.add_argument("files", nargs="+", metavar="FILE", help="files to check; the kind is told by the content")
    p.add_argument("--context", help="check plans against this context")
    p.add_argument("--scenario", help="scenario for contexts and plans (default: surveillance defaults)")
    p.set_defaults(handler=cmd_validate)

    p = sub.add_parser("generate", help="write seeded contexts of a scenario",
                       epilog="example:\n  aehrl generate setting_a --seed 0 --count 10 --out contexts/")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario file or name (setting_a, b, ...)")
    p.add_argument("--seed", type=int, required=True, help="stream seed (non-negative): same seed, same contexts")
    p.add_argument("--count", type=int, required=True, help="how many contexts to write (written one at a time)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for NNN.context.json (created if missing)")
    p.add_argument("--split", choices=("train", "validation", "evaluation"), default="evaluation",
                   help="which disjoint stream")
    p.add_argument("--start", type=int, default=0, help="index of the first context in the stream")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=cmd_generate)

    p = sub.add_parser("simulate", help="simulate a plan on a context",
                       epilog="example:\n  aehrl simulate contexts/000.context.json plan.yaml --seed 1")
    p.add_argument("context", metavar="CONTEXT", help="context file (.json or .yaml), e.g. from aehrl generate")
    p.add_argument("plan", metavar="PLAN", help="plan file (.json or .yaml), e.g. from aehrl baseline or assign")
    p.add_argument("--scenario", help="scenario (human model, deadline, physics settings); default: surveillance")
    p.add_argument("--fidelity", help="simulator, one the scenario offers (default: the scenario's)")
    p.add_argument("--seed", type=int, help="also draw the sampled score with this seed (non-negative)")
    p.add_argument("--json", action="store_true", help="print the whole result as JSON")
    p.set_defaults(handler=cmd_simulate)

    p = sub.add_parser("baseline", help="make a plan with a non-learning baseline (random, greedy, local_search)",
                       epilog="example:\n  aehrl baseline local_search contexts/000.context.json --budget 2000 "
                              "--out plan.yaml")
    p.add_argument("name", metavar="NAME", help="random, greedy, local_search, or one a plugin adds (aehrl plugins)")
    p.add_argument("context", metavar="CONTEXT", help="context file (.json or .yaml)")
    p.add_argument("--seed", type=int, default=0, help="seed of the baseline's own draws")
    p.add_argument("--budget", type=int, help="simulator calls (search baselines; at least 1)")
    p.add_argument("--scenario", help="scenario to plan for (default: surveillance)")
    p.add_argument("--out", metavar="PLAN", help="write the plan here (.json or .yaml); default: stdout")
    p.set_defaults(handler=cmd_baseline)


def cmd_plugins(args: argparse.Namespace) -> int:
    plugins = default_plugins()
    for name, dist, version in plugins.distributions():
        print(f"{name}  ({dist} {version})")
        for kind, names in plugins.parts_of(name).items():
            print(f"    {kind:<15} {', '.join(names)}")
            for planner_name in names if kind == "planners" else ():
                print(f"      {describe(planner(plugins.planners, planner_name))}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    failed = 0
    context = ae.load_context(args.context, scenario=args.scenario) if args.context else None
    for path in args.files:
        try:
            kind = validate_file(path, scenario=args.scenario, context=context)
        except AehrlError as exc:
            print(f"aehrl validate: {exc}", file=sys.stderr)
            failed += 1
        else:
            print(f"ok  {path}  ({kind})")
    return 2 if failed else 0


def cmd_generate(args: argparse.Namespace) -> int:
    from tqdm import tqdm  # defers tqdm (0.2 s): every aehrl command loads this module, only generate draws a bar

    if args.count < 1 or args.seed < 0 or args.start < 0:
        raise AehrlError("--count must be positive, --seed and --start non-negative")
    scenario = ae.load_scenario(args.scenario)
    out = writable(args.out, directory=True)
    width = max(3, len(str(args.start + args.count - 1)))
    stop = args.start + args.count
    existing = sorted(out / name for name in (os.listdir(out) if out.is_dir() else ())  # one listing, not a stat each
                      if args.start <= (_index(name, width) or -1) < stop)
    if existing and not args.force:
        raise ConfigError(f"{len(existing)} file(s) exist already, e.g. {existing[0]} (use --force to overwrite)",
                          source=str(out))
    contexts = ae.generate(scenario, seed=args.seed, count=args.count, split=args.split, start=args.start)
    with tqdm(total=args.count, disable=args.quiet, unit="ctx", desc=scenario.name, leave=False) as bar:
        for n, context in enumerate(contexts, args.start):  # drawn and written one at a time
            ae.dump_data(context.model_dump(mode="json"), out / f"{n:0{width}d}.context.json")
            bar.update()
            raise_dropped_interrupt()
    print(f"wrote {args.count} contexts of {scenario.name} ({args.split}, seed {args.seed}) to {out}")
    return 0


def _index(name: str, width: int) -> int | None:
    """``"007.context.json"`` -> 7 (for this ``width`` of zero padding); None for any other name."""
    stem = name.removesuffix(".context.json")
    return int(stem) if stem != name and stem.isdigit() and stem == f"{int(stem):0{width}d}" else None


def cmd_simulate(args: argparse.Namespace) -> int:
    scenario = ae.load_scenario(args.scenario)
    context = ae.load_context(args.context, scenario=scenario)
    result = ae.simulate(context, args.plan, scenario=scenario, fidelity=args.fidelity, seed=args.seed)
    bound = upper_bound(scenario, context)
    if args.json:
        json.dump({**result.to_data(), "upper_bound": bound}, sys.stdout, indent=1)
        print()
        return 0
    print(f"expected score  {result.expected:.4f}  (normalised {result.normalised:.4f} of {result.total_points:g} points)")
    if bound is not None:
        ratio = f"score / bound {result.expected / bound:.3f}" if bound > 0 else "no plan can score here"
        print(f"upper bound     {bound:.4f}  ({ratio}; no plan can score more on this context)")
    if result.sampled is not None:
        print(f"sampled score   {result.sampled:g}  (seed {result.sample_seed})")
    print(f"makespan        {result.makespan:.1f} s  ({result.fidelity})")
    return 0


def cmd_baseline(args: argparse.Namespace) -> int:
    if args.out:
        writable(args.out)
    plan = ae.baseline(args.name, args.context, scenario=args.scenario, seed=args.seed, budget=args.budget)
    return write_plan(plan, args.out, args.name)


def write_plan(plan, out: str | None, made_by: str) -> int:
    """Write ``plan`` to ``out`` (.json or .yaml), or as YAML to stdout when ``out`` is None."""
    if out:
        ae.dump_data(plan.to_data(), out)
        print(f"wrote {made_by} plan to {out}")
    else:
        sys.stdout.write(yaml.safe_dump(plan.to_data(), sort_keys=False))
    return 0


