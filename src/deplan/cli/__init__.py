"""The ``deplan`` command line: argument parsing, logging, and one-line errors.

Each subcommand is one module of :mod:`deplan.cli` (``NAME``, ``HELP``,
``add_arguments``, ``run``; :mod:`deplan.cli.common`).  Results go to stdout; bad
input exits 2 with a one-line ``deplan: error: ...`` on stderr, never a traceback.
``-v``/``--verbose`` and ``-q``/``--quiet`` are accepted before or after the subcommand.

Importing this package stays light (argparse and rich): the commands import the
planner, Pinocchio, numba, matplotlib and meshcat inside their ``run`` functions, so
that ``deplan --help`` answers at once.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
from collections.abc import Sequence

from deplan import __version__
from deplan.cli import bench as bench_command
from deplan.cli import pareto as pareto_command
from deplan.cli import plan as plan_command
from deplan.cli import plot as plot_command
from deplan.cli import robots as robots_command
from deplan.cli import simulate as simulate_command
from deplan.cli import validate as validate_command
from deplan.cli import view as view_command
from deplan.cli import warmup as warmup_command
from deplan.cli.common import EXIT_BAD_INPUT
from deplan.errors import DeplanError

COMMANDS = (
    plan_command,
    robots_command,
    view_command,
    plot_command,
    validate_command,
    bench_command,
    pareto_command,
    simulate_command,
    warmup_command,
)
VERBOSE_HELP = "log debug messages"
QUIET_HELP = "log errors only"


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors exit 2 with one line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"deplan: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def _add_log_flags(p: argparse.ArgumentParser, quiet_help: str, after: bool) -> None:
    """``-v``/``--verbose`` and ``-q``/``--quiet``; after the subcommand they default to
    "not given" (SUPPRESS), so that they do not undo the same flag given before it."""
    default = argparse.SUPPRESS if after else False
    p.add_argument("-v", "--verbose", action="store_true", default=default, help=VERBOSE_HELP)
    p.add_argument("-q", "--quiet", action="store_true", default=default, help=quiet_help)
    if after:  # and after a sub-subcommand (deplan bench run ... -q)
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for nested in action.choices.values():
                    _add_log_flags(nested, quiet_help, after=True)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="deplan", description="Energy-optimal arm path planning with DE.")
    parser.add_argument("--version", action="version", version=f"deplan {__version__}")
    _add_log_flags(parser, QUIET_HELP, after=False)
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, help=command.HELP, description=command.HELP)
        command.add_arguments(p)
        _add_log_flags(p, getattr(command, "QUIET_HELP", QUIET_HELP), after=True)
    return parser


def _log_level(args: argparse.Namespace) -> int:
    if args.verbose:
        return logging.DEBUG
    return logging.ERROR if args.quiet else logging.WARNING


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``deplan`` with ``argv`` (default: the process's arguments); the exit status."""
    from rich.console import Console

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # bare `deplan`: how to use it, on stdout
        sys.stdout.write(parser.format_help())
        return EXIT_BAD_INPUT
    level = _log_level(args)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    root, numba_log = logging.getLogger(), logging.getLogger("numba")
    previous = root.level, numba_log.level
    root.setLevel(level)
    numba_log.setLevel(max(logging.WARNING, level))
    # At least 110 columns, so tables stay readable when the output is piped.
    console = Console(width=max(110, shutil.get_terminal_size((110, 24)).columns))
    try:
        for command in COMMANDS:
            if args.command == command.NAME:
                return command.run(args, console)
    except DeplanError as exc:
        print(f"deplan: error: {' '.join(str(exc).splitlines())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"deplan: error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:  # main() may run inside a longer process (tests, notebooks)
        root.setLevel(previous[0])
        numba_log.setLevel(previous[1])
    parser.error(f"unknown command {args.command!r}")
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
