"""The plan summary's rows about the executed motion (``deplan plan``'s table)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from deplan.planning.result import Plan


def duration(plan: Plan) -> float:
    """The motion's duration (s): its last waypoint's time (the executed time law's)."""
    return float(plan.t[-1]) if len(plan.t) else 0.0


def executed_rows(plan: Plan) -> list[tuple[str, str]]:
    """The summary's rows of the executed motion: its time scale and peak fractions of the
    limits, and its own collision check."""
    motion = plan.trajectory
    if motion is None:
        return []
    robot = plan.robot
    fractions = motion.peak_fractions(
        robot.velocity_limit, robot.acceleration_limit, robot.effort_limit
    )
    peaks = ", ".join(
        f"{name} {'unknown' if not math.isfinite(value) else f'{value:.2f}'}"
        for name, value in fractions.items()
    )
    rows = [
        (
            "executed motion",
            f"{motion.duration:.2f} s at {motion.rate_hz:g} Hz, slowed {motion.time_scale:.3f}x; "
            f"peak / limit: {peaks}",
        )
    ]
    check = plan.motion_check
    if check is not None and not math.isinf(check.min_clearance):
        rows.append(
            ("executed motion clearance", f"{check.min_clearance * 1000:.1f} mm at t = "
             f"{check.time_of_min:.2f} s ({check.samples} samples)")
        )
    return rows
