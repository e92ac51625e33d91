"""``deplan warmup``: compile the numba kernels once, so that the first plan is quick.

numba compiles each kernel on its first call in an environment and keeps it in its
on-disk cache (``deplan/*/__pycache__``, or ``NUMBA_CACHE_DIR``); later processes load it
in well under a second.  This command plans small problems that reach every kernel the
examples use -- the paper's arm (by name and from its URDF) on the analytic and the
kernel backends, a UR5 among a
box, a capsule, a cylinder and a moving ball on the kernel backend -- with tiny budgets,
and says how long it took.  Run it once after installing (or after upgrading numba); it
prints the time each part took.  The measured first-run costs are in the README.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from rich.console import Console

from deplan.cli.common import EXIT_OK, Progress

NAME = "warmup"
HELP = "compile the numba kernels once (about a minute), so that the first plan is quick"

#: tiny budgets: the kernels are compiled for the types they are called with, not the sizes
SMALL = {
    "max_steps": 30,
    "time_limit": 60.0,
    "de": {"population": 6, "generations": 2},
    "path": {"population": 6, "generations": 2, "restarts": 0},
}


#: the paper's cost (examples/paper.toml): its obstacle model and normalisation
PAPER = {"cost": {"obstacle_model": "clearance", "safety_margin": 0.05, "normalize": True}}


def problems() -> list[tuple[str, dict[str, Any]]]:
    """The small scenarios planned (name, scenario table)."""
    arm = {
        "robot": {"name": "arm3dof"},
        "start": {"q_deg": [-60.0, 30.0, 60.0]},
        "goal": {"position": [0.70, 0.40, 0.88]},
        "obstacle": [  # the paper's three moving spheres (examples/paper.toml)
            {"center": [0.05, 1.0, 0.95], "velocity": [0.0, -0.3, 0.0], "radius": 0.1},
            {"center": [0.6, -0.3, 0.6], "velocity": [0.0, 0.15, 0.05], "radius": 0.13},
            {"center": [-0.3, 0.6, 1.6], "velocity": [0.1, 0.0, -0.2], "radius": 0.12},
        ],
    }
    ur5 = {
        "robot": {"name": "ur5"},
        "start": {"q_deg": [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]},
        "goal": {"position": [0.25, 0.48, 0.25]},
        "obstacle": [
            {"shape": "box", "center": [0.42, 0.32, 0.12], "size": [0.12, 0.12, 0.24]},
            {"shape": "capsule", "center": [-0.4, -0.4, 0.3], "radius": 0.05, "length": 0.2},
            {"shape": "cylinder", "center": [-0.4, 0.4, 0.3], "radius": 0.05, "length": 0.2},
            {"center": [0.45, 0.45, 0.40], "velocity": [-0.25, 0.0, 0.0], "radius": 0.08},
        ],
    }
    # as examples/paper.toml loads it: from its URDF (no floor), the paper's drives
    urdf = Path(__file__).resolve().parents[1] / "robot" / "data" / "arm3dof.urdf"
    paper = arm | {"robot": {"urdf": str(urdf), "ee_frame": "ee", "drive": {"preset": "arm3dof"}}}
    return [
        ("paper arm, analytic backend", arm | {"planner": SMALL | {"backend": "analytic"} | PAPER}),
        ("paper arm from its URDF", paper | {"planner": SMALL | {"backend": "analytic"} | PAPER}),
        ("paper arm, kernel backend", arm | {"planner": SMALL}),
        ("UR5, kernel backend", ur5 | {"planner": SMALL}),
    ]


def add_arguments(p: argparse.ArgumentParser) -> None:
    del p  # no options


def run(args: argparse.Namespace, console: Console) -> int:
    import logging

    from deplan.config.scenario import Scenario
    from deplan.planning import plan

    began, parts = time.perf_counter(), []
    logging.getLogger("deplan").setLevel(logging.ERROR)  # the tiny plans' own warnings
    todo = problems()
    with Progress("warmup", args.quiet, total=len(todo)) as progress:
        for k, (name, table) in enumerate(todo):
            progress.update(f"compiling: {name}", k)
            start = time.perf_counter()
            plan(Scenario.from_dict(table))
            parts.append((name, time.perf_counter() - start))
    if not args.quiet:
        for name, seconds in parts:
            console.print(f"{name}: {seconds:.1f} s")
    console.print(f"deplan: kernels compiled and cached in {time.perf_counter() - began:.1f} s")
    return EXIT_OK
