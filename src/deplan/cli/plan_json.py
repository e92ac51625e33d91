"""What ``deplan plan --json`` prints: one JSON object with the plan's result in SI units
and the files written (the keys are listed in ``docs/plan-format.md``)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from deplan.cli.motion_rows import duration
from deplan.numbers import finite_or_none

if TYPE_CHECKING:
    from deplan.planning.result import Plan


def json_result(plan: Plan, args: argparse.Namespace) -> dict[str, Any]:
    """What ``--json`` prints: the plan's result in SI units, and the files written
    (None when not asked for).  Numbers that are not finite are null."""
    check = plan.path_check
    mechanical = None if plan.metrics is None else finite_or_none(plan.metrics.energy.energy)
    return {
        "status": plan.status,
        "reached": plan.reached,
        "message": plan.message,
        "steps": plan.steps,
        "duration_s": duration(plan),
        "goal_error_m": finite_or_none(plan.goal_error),
        "energy_J": mechanical,
        "energy_mechanical_J": mechanical,
        "energy_electrical_J": (
            None
            if plan.metrics is None or plan.metrics.electrical is None
            else finite_or_none(plan.metrics.electrical.energy)
        ),
        "ee_path_length_m": None if plan.metrics is None else plan.metrics.ee_path_length_m,
        "joint_travel_rad": None if plan.metrics is None else list(plan.metrics.joint_travel_rad),
        "joint_travel_total_rad": (
            None if plan.metrics is None else plan.metrics.joint_travel_total_rad
        ),
        "min_clearance_m": None if check is None else finite_or_none(check.min_clearance),
        "planning_time_s": plan.planning_time_s,
        "time_limit_hit": plan.time_limit_hit,
        "method": plan.method,
        "backend": plan.backend,
        "seed": plan.seed,
        "plan_file": None if args.out is None else str(args.out),
        "csv_file": None if args.csv is None else str(args.csv),
        "html_file": None if args.html is None else str(args.html),
        "plots_dir": None if args.plots is None else str(args.plots),
    }
