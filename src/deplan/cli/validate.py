"""``deplan validate PLAN.json``: check a plan independently of the planner.

Exit status 0 when the plan is valid, 1 when it is not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console

from deplan.cli.common import EXIT_NOT_REACHED, EXIT_OK

if TYPE_CHECKING:
    from rich.table import Table

    from deplan.validate import ValidationReport

NAME = "validate"
HELP = "check a plan file: limits, continuous collisions, goal, energy"
QUIET_HELP = "print only the one-line verdict (and log errors only)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", type=Path, help="plan JSON file (deplan.plan/1 or /2)")
    p.add_argument(
        "--spacing",
        type=float,
        help="largest motion of any point between collision samples (m; default 0.005, "
        "the validator's DEFAULT_SPACING)",
    )


def report_table(report: ValidationReport) -> Table:
    from rich.table import Table

    table = Table(
        title=f"validation: {'valid' if report.valid else 'INVALID'}",
        show_header=False,
        title_justify="left",
    )
    table.add_column("check", style="bold")
    table.add_column("result")
    for name, ok in report.checks.items():
        table.add_row(name.replace("_", " "), "ok" if ok else "[red]failed[/red]")
    from deplan.world.clearance_kinds import describe_clearances

    m = report.metrics
    clearance = (
        "no obstacle or self pair"
        if math.isinf(report.min_clearance_m)
        else f"{report.min_clearance_m * 1000:.1f} mm at t = {report.min_clearance_time_s:.3f}"
        f" s ({report.min_clearance_pair})"
    )
    rows = [
        (
            "clearances",
            describe_clearances(
                {
                    "obstacle": report.obstacle_clearance_m,
                    "floor": report.floor_clearance_m,
                    "self": report.self_clearance_m,
                }
            ),
        ),
        ("least clearance", clearance),
        (
            "collision samples",
            f"{report.samples} (every {report.spacing_m * 1000:.1f} mm of motion)",
        ),
        (
            "goal error",
            f"{report.goal_error_m * 1000:.2f} mm (tolerance "
            f"{report.goal_tolerance_m * 1000:.1f} mm)",
        ),
        ("steps / duration", f"{m.steps} / {m.duration_s:.2f} s"),
        (
            "path length",
            f"{m.joint_path_length_rad:.3f} rad in joints, "
            f"{m.ee_path_length_m:.3f} m of end effector",
        ),
        *(
            []
            if m.electrical is None
            else [("electrical energy", f"{m.electrical.energy:.3f} J (the plan's drives)")]
        ),
        ("mechanical energy", f"{m.energy.energy:.3f} J (clamped cubic spline time law)"),
        ("peak torque", ", ".join(f"{x:.1f}" for x in m.energy.peak_torque) + " N m"),
    ]
    if report.exempt_pairs:
        rows.insert(
            1,
            (
                "not measured",
                ", ".join(report.exempt_pairs)
                + " (they cannot change height, or both their ends rest)",
            ),
        )
    for key, value in rows:
        table.add_row(key, value)
    return table


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.io.plan_reader import read_plan
    from deplan.validate import DEFAULT_SPACING, validate_plan

    spacing = DEFAULT_SPACING if args.spacing is None else args.spacing
    report = validate_plan(read_plan(args.plan), spacing=spacing)
    if not args.quiet:
        console.print(report_table(report))
        for problem in report.problems:
            console.print(f"  [red]-[/red] {problem}")
    verdict = "valid" if report.valid else f"invalid: {report.problems[0]}"
    print(f"deplan: {args.plan}: {verdict}")
    return EXIT_OK if report.valid else EXIT_NOT_REACHED
