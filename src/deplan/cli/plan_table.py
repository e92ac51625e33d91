"""The human summary of a plan that ``deplan plan`` prints: a rich table, SI units,
each row labelled."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from deplan.cli.motion_rows import duration, energy_rows, executed_rows, travel_rows

if TYPE_CHECKING:
    from rich.table import Table

    from deplan.planning.result import Plan


def summary_table(plan: Plan) -> Table:
    """The human summary of a plan (SI units, labelled)."""
    from rich.table import Table

    table = Table(title=f"deplan: {plan.status}", show_header=False, title_justify="left")
    table.add_column("quantity", style="bold")
    table.add_column("value")
    check = plan.path_check
    rows = [
        ("status", plan.status),
        (
            "method / backend / obstacle model",
            f"{plan.method} / {plan.backend} / {plan.obstacle_model}",
        ),
        ("steps (motion time)", f"{plan.steps} ({duration(plan):.2f} s)"),
        (
            "goal error",
            f"{plan.goal_error * 1000:.2f} mm (tolerance {plan.goal_tolerance * 1000:.1f} mm)",
        ),
    ]
    rows += energy_rows(plan)
    rows += [
        (
            "the paper's energy proxy sum |dP| + sum K",
            f"{plan.energy_proxy:.3f} J (sum |dP| potential change "
            f"{plan.potential_change.sum():.3f} J, sum K kinetic energy "
            f"{plan.kinetic.sum():.3f} J)",
        ),
    ]
    rows += travel_rows(plan)
    if plan.search_history is not None:
        rows.append(
            (
                "whole-path search: best seed -> result",
                f"{plan.search_seed_energy:.3f} J -> {plan.search_energy:.3f} J",
            )
        )
    if check is not None:
        clearance = (
            "no obstacles"
            if math.isinf(check.min_clearance)
            else (
                f"{check.describe()}; the least at t = {check.time_of_min:.2f} s "
                f"({check.samples} samples, every {check.resolution * 1000:.0f} mm of motion)"
            )
        )
        rows.append(("waypoint path: clearances", clearance))
    rows += executed_rows(plan)
    rows += first_valid_rows(plan)
    rows += [
        ("planning time", f"{plan.planning_time_s:.3f} s"),
        ("evaluations", f"{plan.evaluations:,} ({plan.evaluations_per_second:,.0f} /s)"),
    ]
    for key, value in rows:
        table.add_row(key, value)
    return table


def first_valid_rows(plan) -> list[tuple[str, str]]:
    """The time to the first valid motion and the best energy over time, when measured."""
    rows = []
    if plan.first_valid_s is not None:
        rows.append(("first valid motion", f"after {plan.first_valid_s * 1000:.0f} ms"))
    if plan.energy_over_time is not None and len(plan.energy_over_time):
        steps = ", ".join(f"{e:.2f} J at {t:.2f} s" for t, e in plan.energy_over_time)
        rows.append(("best energy over time", steps))
    return rows
