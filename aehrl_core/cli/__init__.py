"""The ``aehrl`` command: thin wrappers over the Python API.

Every bad input ends as one line on stderr and exit status 2, never a traceback. Each
command module adds its subcommands with ``add_commands(subparsers)``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from aehrl_core.errors import AehrlError

#: command modules, in the order ``aehrl --help`` lists them
COMMAND_MODULES = ("aehrl_core.cli.mission", "aehrl_core.cli.learn", "aehrl_core.cli.experiment",
                   "aehrl_core.cli.pictures", "aehrl_core.cli.sweep")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from aehrl_core import __version__

    parser = _Parser(prog="aehrl", description="Initial task assignment for multi-human multi-robot teams (AeHRL).")
    parser.add_argument("--version", action="version", version=f"aehrl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except AehrlError as exc:
        print(f"aehrl {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"aehrl {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
