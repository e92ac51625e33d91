"""``deplan view PLAN``: show a plan in the browser (meshcat on 127.0.0.1), or as offline HTML.

Without ``--html`` it serves the scene until Ctrl-C (or SIGTERM) and exits 0;
with ``--html FILE`` it writes one self-contained page and exits.  A bad plan
file, a robot that no longer loads or a port that is taken exits 2.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from rich.console import Console

from deplan.cli.common import EXIT_OK, check_output_file
from deplan.cli.live_view import (
    add_viewer_arguments,
    announce,
    serve_until_interrupted,
    start_viewer,
    stop_on_sigterm,
)

NAME = "view"
HELP = "show a plan in the browser (meshcat), or write it as one offline HTML file"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", type=Path, help="plan JSON file (deplan plan --out)")
    p.add_argument("--html", type=Path, metavar="FILE", help="write a self-contained HTML page")
    p.add_argument(
        "--no-autoplay", action="store_true", help="with --html: do not start the animation"
    )
    p.add_argument(
        "--at",
        type=float,
        metavar="SECONDS",
        help="with --html: open the page paused at this time of the plan (s)",
    )
    add_viewer_arguments(p)


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.errors import DeplanError
    from deplan.io.plan_reader import read_plan

    if args.at is not None and (args.html is None or not math.isfinite(args.at) or args.at < 0):
        raise DeplanError(f"--at {args.at}: expected a time >= 0 s, with --html")
    check_output_file("--html", args.html)
    plan = read_plan(args.plan)
    if args.html:
        from deplan.viewer import write_html

        path = write_html(
            plan,
            args.html,
            collision=args.collision,
            autoplay=not args.no_autoplay,
            at_time=args.at,
        )
        console.print(f"wrote html: {path} ({path.stat().st_size / 1e6:.1f} MB)")
        return EXIT_OK
    from deplan.viewer import plan_source

    source = plan_source(plan)
    source.robot()  # a robot that does not load fails here, before any server starts
    with stop_on_sigterm():
        viewer = start_viewer(args)
        try:
            viewer.show_plan(source)
            announce(viewer, args, console)
        except BaseException:
            viewer.close()
            raise
        serve_until_interrupted(viewer, console)
    return EXIT_OK
