"""The ``deplan`` command line: argument parsing, logging, and one-line errors.

Each subcommand lives in :mod:`deplan.cli.common`.  Bad input exits 2 with a
one-line ``deplan: error: ...`` on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
from collections.abc import Sequence

from rich.console import Console

from deplan.cli import bench as bench_command
from deplan.cli import plan as plan_command
from deplan.cli import plot as plot_command
from deplan.cli import robots as robots_command
from deplan.cli import validate as validate_command
from deplan.cli import view as view_command
from deplan.cli.common import EXIT_BAD_INPUT
from deplan.errors import DeplanError

COMMANDS = (
    plan_command,
    robots_command,
    view_command,
    plot_command,
    validate_command,
    bench_command,
)


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors exit 2 with one line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"deplan: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="deplan", description="Energy-optimal arm path planning with DE.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in COMMANDS:
        command.add_arguments(sub.add_parser(command.NAME, help=command.HELP))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    logging.getLogger("numba").setLevel(logging.WARNING)
    # At least 110 columns, so tables stay readable when the output is piped.
    console = Console(width=max(110, shutil.get_terminal_size((110, 24)).columns))
    try:
        for command in COMMANDS:
            if args.command == command.NAME:
                return command.run(args, console)
    except DeplanError as exc:
        print(f"deplan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"deplan: error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    parser.error(f"unknown command {args.command!r}")
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
