"""What ``deplan plan --json`` prints: one JSON object with the plan's result in SI units
and the files written (the keys are listed in ``docs/plan-format.md``)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from deplan.cli.motion_rows import duration
from deplan.numbers import finite_or_none

if TYPE_CHECKING:
    from deplan.planning.result import Plan


def energy_keys(plan: Plan) -> dict[str, Any]:
    """The energies of ``--json``, the minimised one first: ``energy_minimised``
    (``electrical`` or ``mechanical``) and its value ``energy_minimised_J``,
    ``energy_electrical_J`` (null for an arm without drive parameters),
    ``energy_mechanical_J``, ``energy_proxy_J`` (the paper's ``sum |dP| + sum K``), and
    ``energy_J``, the mechanical energy under its old name."""
    metrics = plan.metrics
    mechanical = None if metrics is None else finite_or_none(metrics.energy.energy)
    return {
        "energy_minimised": None if metrics is None else metrics.minimised,
        "energy_minimised_J": None if metrics is None else finite_or_none(metrics.planned_energy),
        "energy_electrical_J": (
            None
            if metrics is None or metrics.electrical is None
            else finite_or_none(metrics.electrical.energy)
        ),
        "energy_mechanical_J": mechanical,
        "energy_proxy_J": finite_or_none(plan.energy_proxy),
        "energy_J": mechanical,
    }


def clearance_keys(check) -> dict[str, float | None]:
    """``min_clearance_m`` (the smallest of the three) and ``obstacle_clearance_m``,
    ``floor_clearance_m``, ``self_clearance_m`` of a
    :class:`~deplan.collision.path_check.PathCheck` (the executed motion's where there is
    one, as ``deplan validate`` measures; :mod:`deplan.world.clearance_kinds`); null when there
    is nothing of that kind, or no check."""
    if check is None:
        return dict.fromkeys(
            ("min_clearance_m", "obstacle_clearance_m", "floor_clearance_m", "self_clearance_m")
        )
    out = {"min_clearance_m": finite_or_none(check.min_clearance)}
    out.update(
        {f"{kind}_clearance_m": finite_or_none(value) for kind, value in check.kinds.items()}
    )
    return out


def json_result(plan: Plan, args: argparse.Namespace) -> dict[str, Any]:
    """What ``--json`` prints: the plan's result in SI units, and the files written
    (None when not asked for).  Numbers that are not finite are null."""
    check = plan.path_check
    return {
        "status": plan.status,
        "reached": plan.reached,
        "message": plan.message,
        "steps": plan.steps,
        "duration_s": duration(plan),
        "goal_error_m": finite_or_none(plan.goal_error),
        **energy_keys(plan),
        "ee_path_length_m": None if plan.metrics is None else plan.metrics.ee_path_length_m,
        "joint_travel_rad": None if plan.metrics is None else list(plan.metrics.joint_travel_rad),
        "joint_travel_total_rad": (
            None if plan.metrics is None else plan.metrics.joint_travel_total_rad
        ),
        **clearance_keys(plan.motion_check if plan.motion_check is not None else check),
        "planning_time_s": plan.planning_time_s,
        "first_valid_s": plan.first_valid_s,
        "energy_over_time": (
            None
            if plan.energy_over_time is None
            else [[float(t), float(e)] for t, e in plan.energy_over_time]
        ),
        "time_limit_hit": plan.time_limit_hit,
        "method": plan.method,
        "backend": plan.backend,
        "seed": plan.seed,
        "plan_file": None if args.out is None else str(args.out),
        "csv_file": None if args.csv is None else str(args.csv),
        "html_file": None if args.html is None else str(args.html),
        "plots_dir": None if args.plots is None else str(args.plots),
    }
