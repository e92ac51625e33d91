"""``deplan plot PLAN DIR``: write the plan's figures (PNG) into DIR.

The paper's Fig. 5 (DE convergence) and Fig. 6 (distance to the goal), joint
angles with their limits, clearance with the safety margin, and energy per step
(:mod:`deplan.plots`).  A bad plan file or an unwritable folder exits 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from deplan.cli.common import EXIT_OK, check_output_dir

NAME = "plot"
HELP = "write a plan's figures (paper Fig. 5 and 6, joints, clearance, energy) as PNG"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", type=Path, help="plan JSON file (deplan plan --out)")
    p.add_argument("directory", type=Path, help="folder for the PNG files (made if missing)")


def print_written(written: dict[str, Path], console: Console) -> None:
    for path in written.values():
        console.print(f"wrote figure: {path}", soft_wrap=True)


def run(args: argparse.Namespace, console: Console) -> int:
    check_output_dir("DIR", args.directory)
    from deplan.io.plan_reader import read_plan
    from deplan.plots import write_plots

    written = write_plots(read_plan(args.plan), args.directory)
    print_written(written, console)
    return EXIT_OK
