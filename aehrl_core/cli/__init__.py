"""The ``aehrl`` command: thin wrappers over the Python API.

Every bad input ends as one line on stderr and exit status 2, never a traceback. Each
command module adds its subcommands with ``add_commands(subparsers)``.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import sys
from collections.abc import Sequence

from aehrl_core.errors import AehrlError
from aehrl_core.signals import interrupted_message, keyboard_interrupts
from aehrl_core.version import __version__

#: command modules, in the order ``aehrl --help`` lists them
COMMAND_MODULES = ("aehrl_core.cli.mission", "aehrl_core.cli.learn", "aehrl_core.cli.experiment",
                   "aehrl_core.cli.pictures", "aehrl_core.cli.sweep")


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown after each help text (not the empty ones: None, False, []); epilog examples kept as written."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        empty = action.default is None or action.default is False or action.default == [] \
            or action.default == argparse.SUPPRESS
        if empty or "default" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), exit status 2, no abbreviated options
    (``--iteration`` is not silently ``--iterations``), and defaults in the help."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="aehrl", description="Initial task assignment for multi-human multi-robot teams (AeHRL).",
                     epilog="Run 'aehrl COMMAND --help' for a command's arguments and examples.")
    parser.add_argument("--version", action="version", version=f"aehrl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_commands(sub)
    _describe(parser)
    return parser


def _describe(parser: argparse.ArgumentParser) -> None:
    """A subcommand without a description of its own gets its help line from the list (``aehrl plot map --help``)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for listed in action._choices_actions:
                child = action.choices[listed.dest]
                if child.description is None:
                    child.description = listed.help
                _describe(child)


def _unrecognized(parser: argparse.ArgumentParser, args: argparse.Namespace, extra: list[str]) -> None:
    """argparse's "unrecognized arguments" error, from the subcommand's parser, with the nearest option named."""
    found = True
    while found:  # down to the subcommand that was chosen (aehrl plot timeline: two levels)
        found = False
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction) and getattr(args, action.dest, None) in action.choices:
                parser, found = action.choices[getattr(args, action.dest)], True
                break
    options = [o for action in parser._actions for o in action.option_strings if o.startswith("--")]
    hint = ""
    for word in extra:
        near = difflib.get_close_matches(word.split("=")[0], options, n=1) if word.startswith("--") else []
        if near:
            hint = f" (did you mean {near[0]}?)"
            break
    parser.error(f"unrecognized arguments: {' '.join(extra)}{hint}")


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        _unrecognized(parser, args, extra)
    try:
        with keyboard_interrupts():  # Ctrl-C (or kill -INT) stops every command, however it was started
            return int(args.handler(args) or 0)
    except AehrlError as exc:
        print(f"aehrl {args.command}: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file that vanished or a full disk mid-run: still one line, not a traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"aehrl {args.command}: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"aehrl {args.command}: {interrupted_message(exc)}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
