"""The live viewer as the commands use it (``deplan view``, ``deplan plan --view``): its
options, starting it on 127.0.0.1, announcing the URL, serving until Ctrl-C or SIGTERM."""

from __future__ import annotations

import argparse
import ipaddress
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from rich.console import Console

if TYPE_CHECKING:
    from deplan.viewer import LiveViewer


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
