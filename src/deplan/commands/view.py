"""``deplan view PLAN``: show a plan in the browser (meshcat on 127.0.0.1), or as offline HTML.

Without ``--html`` it serves the scene until Ctrl-C (or SIGTERM) and exits 0;
with ``--html FILE`` it writes one self-contained page and exits.  A bad plan
file, a robot that no longer loads or a port that is taken exits 2.
"""

from __future__ import annotations

import argparse
import ipaddress
import math
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console

from deplan.commands import EXIT_OK

if TYPE_CHECKING:
    from deplan.viewer import LiveViewer

NAME = "view"
HELP = "show a plan in the browser (meshcat), or write it as one offline HTML file"


def add_viewer_arguments(p: argparse.ArgumentParser) -> None:
    """The live viewer's options, shared with ``deplan plan --view``."""
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the viewer listens on (default 127.0.0.1: this machine only; "
        "0.0.0.0 lets anyone who can reach this machine watch)",
    )
    p.add_argument(
        "--port", type=int, help="web port of the viewer (default: first free from 7000)"
    )
    p.add_argument("--no-browser", action="store_true", help="do not open the viewer in a browser")
    p.add_argument(
        "--collision", action="store_true", help="draw the collision capsules, not the meshes"
    )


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


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@contextmanager
def stop_on_sigterm() -> Iterator[None]:
    """Turn SIGTERM into KeyboardInterrupt while inside, so servers are stopped cleanly."""

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def start_viewer(args: argparse.Namespace) -> LiveViewer:
    """A :class:`~deplan.viewer.LiveViewer` from the command's options."""
    from deplan.viewer import LiveViewer

    return LiveViewer(args.host, args.port, collision=args.collision)


def announce(viewer: LiveViewer, args: argparse.Namespace, console: Console) -> None:
    """Print where the viewer is, and open it in the browser unless ``--no-browser``."""
    where = (
        f"listening on {args.host} only"
        if is_loopback(args.host)
        else f"[bold yellow]listening on {args.host}: anyone who can reach this machine "
        f"can watch[/bold yellow]"
    )
    console.print(f"viewer: {viewer.url} ({where})", soft_wrap=True)
    sys.stdout.flush()
    if not args.no_browser and not viewer.open_browser():
        console.print("no browser to open here: open the address above", soft_wrap=True)
    sys.stdout.flush()


def serve_until_interrupted(viewer: LiveViewer, console: Console) -> None:
    """Keep ``viewer`` up until Ctrl-C or SIGTERM, then stop it."""
    console.print("Ctrl-C to stop the viewer", soft_wrap=True)
    sys.stdout.flush()
    try:
        viewer.wait()
    except KeyboardInterrupt:
        console.print("viewer stopped")
    finally:
        viewer.close()


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.errors import DeplanError
    from deplan.plan import read_plan

    if args.at is not None and (args.html is None or not math.isfinite(args.at) or args.at < 0):
        raise DeplanError(f"--at {args.at}: expected a time >= 0 s, with --html")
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
