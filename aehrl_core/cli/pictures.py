"""``aehrl plot``: pictures of one mission (timeline, map), of a trained model's attention, of training runs
across seeds (curves) and of an evaluation report (pareto)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import aehrl_core as ae
from aehrl_core.cli.paths import writable
from aehrl_core.errors import AehrlError
from aehrl_core.pictures.attention import attention_map
from aehrl_core.pictures.comparison import pareto
from aehrl_core.pictures.mission import mission_map, timeline
from aehrl_core.pictures.training import learning_curves, run_curves
from aehrl_core.plugins import nearest

#: what ``--out`` may end with (matplotlib writes them without extra dependencies)
FORMATS = (".png", ".svg", ".pdf")


def add_commands(sub: argparse._SubParsersAction) -> None:
    plot = sub.add_parser("plot", help="draw a plan's timeline or map, or a trained model's attention")
    figures = plot.add_subparsers(dest="figure", required=True, metavar="FIGURE", parser_class=type(plot))

    for name, text in (("timeline", "Gantt chart of the simulated plan: robots and humans over time"),
                       ("map", "the area: POIs, base, each robot's route, who classified each POI")):
        p = figures.add_parser(name, help=text)
        p.add_argument("context", metavar="CONTEXT", help="context file (.json or .yaml)")
        p.add_argument("plan", metavar="PLAN", help="plan file (.json or .yaml)")
        p.add_argument("--out", required=True, metavar="FILE.png", help="picture to write (.png, .svg or .pdf)")
        p.add_argument("--scenario", help="scenario (human model, deadline, fidelity); default: surveillance")
        p.add_argument("--title", default="", help="title above the picture")
        p.set_defaults(handler=cmd_mission, draw=name)

    p = figures.add_parser("attention", help="HCA attention heat map of one option (the paper's Fig. 5)")
    p.add_argument("checkpoint", metavar="CHECKPOINT", help="directory written by aehrl train")
    p.add_argument("context", metavar="CONTEXT", help="context file (.json or .yaml)")
    p.add_argument("--option", required=True, metavar="N", help="option index (0-based) or name")
    p.add_argument("--attribute", choices=("humans", "robots", "tasks"), default="humans",
                   help="rows of the map")
    p.add_argument("--head", default="mean", help="'mean' over heads or a head index")
    p.add_argument("--out", required=True, metavar="FILE.png", help="picture to write (.png, .svg or .pdf)")
    p.set_defaults(handler=cmd_attention)

    p = figures.add_parser("curves", help="validation score against simulated plans and seconds, seeds as bands")
    p.add_argument("runs", nargs="+", metavar="RUN", help="directories written by aehrl train (one setting; "
                                                          "the seeds of a model make its band)")
    p.add_argument("--out", required=True, metavar="FILE.png", help="picture to write (.png, .svg or .pdf)")
    p.add_argument("--title", default="", help="title above the picture")
    p.set_defaults(handler=cmd_curves)

    p = figures.add_parser("pareto", help="APS against planning time per plan for every contender of a report")
    p.add_argument("report", metavar="REPORT.json", help="report written by aehrl evaluate")
    p.add_argument("--out", required=True, metavar="FILE.png", help="picture to write (.png, .svg or .pdf)")
    p.add_argument("--title", default="", help="title above the picture")
    p.set_defaults(handler=cmd_pareto)


def _out(value: str) -> Path:
    path = Path(value)
    if path.suffix.lower() not in FORMATS:
        raise AehrlError(f"--out {value}: the file must end in {', '.join(FORMATS)}")
    return writable(path)


def cmd_mission(args: argparse.Namespace) -> int:
    out = _out(args.out)
    scenario = ae.load_scenario(args.scenario)
    context = ae.load_context(args.context, scenario=scenario)
    result = ae.simulate(context, args.plan, scenario=scenario)
    draw = timeline if args.draw == "timeline" else mission_map
    picture = draw(context, result, out, title=args.title)
    print(f"wrote {picture.path}")
    return 0


def resolve_option(value: str, names: list[str]) -> str:
    """An option given by 0-based index or by name -> its name."""
    if value.isdigit():
        index = int(value)
        if index >= len(names):
            raise AehrlError(f"option {index} does not exist: the model has {len(names)} options "
                             f"(0..{len(names) - 1}: {', '.join(names)})")
        return names[index]
    if value in names:
        return value

    raise AehrlError(f"unknown option '{value}'{nearest(value, names)} (options: {', '.join(names)})")


def cmd_attention(args: argparse.Namespace) -> int:
    out = _out(args.out)
    policy = ae.load_policy(args.checkpoint)
    option = resolve_option(args.option, policy.policy.option_names)
    context = ae.load_context(args.context, scenario=policy.scenario)
    attention = policy.attention(context)
    picture = attention_map(context, attention, option, out, attribute=args.attribute, head=args.head)
    print(f"wrote {picture.path}")
    return 0


def cmd_curves(args: argparse.Namespace) -> int:
    out = _out(args.out)
    by_setting = run_curves(args.runs)
    if len(by_setting) > 1:
        raise AehrlError(f"these runs are of {len(by_setting)} settings ({', '.join(sorted(by_setting))}): "
                         "draw one setting at a time")
    ((setting, runs),) = by_setting.items()
    picture = learning_curves(runs, out, title=args.title or f"learning curves on {setting}")
    print(f"wrote {picture.path}")
    return 0


def cmd_pareto(args: argparse.Namespace) -> int:
    out = _out(args.out)
    try:
        report = json.loads(Path(args.report).read_text(encoding="utf-8"))
        picture = pareto(report, out, title=args.title)
    except OSError as exc:
        raise AehrlError(f"{args.report}: cannot read the report ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise AehrlError(f"{args.report}: not a report of aehrl evaluate ({type(exc).__name__}: {exc})") from None
    print(f"wrote {picture.path}")
    return 0
