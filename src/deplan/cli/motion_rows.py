"""The plan summary's rows about the executed motion (``deplan plan``'s table)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from deplan.planning.result import Plan


def duration(plan: Plan) -> float:
    """The motion's duration (s): its last waypoint's time (the executed time law's)."""
    return float(plan.t[-1]) if len(plan.t) else 0.0


def energy_rows(plan: Plan) -> list[tuple[str, str]]:
    """The summary's energy rows, the energy the plan minimised first and marked: the
    electrical energy (for an arm with drive parameters) and the mechanical energy, each
    over the motion's duration; the greedy plan's energy (the plan's own energy model)
    beside it."""
    metrics = plan.metrics
    if metrics is None:
        return []
    over = f" over {duration(plan):.2f} s"
    rows = []
    drive = plan.robot.drive
    if metrics.electrical is not None and drive is not None:
        rows.append(
            (
                "electrical",
                f"electrical energy (drives, regeneration {drive.regeneration})",
                f"{metrics.electrical.energy:.3f} J{over}",
            )
        )
    rows.append(
        (
            "mechanical",
            "mechanical energy (spline time law)",
            f"{metrics.energy.energy:.3f} J{over}",
        )
    )
    rows.sort(key=lambda row: row[0] != metrics.minimised)
    out = [
        (f"{label}, minimised" if model == metrics.minimised else label, value)
        for model, label, value in rows
    ]
    notes = []
    if plan.greedy_energy is not None:
        notes.append(f"the greedy plan: {plan.greedy_energy:.3f} J")
    if plan.rescued_at_step is not None:
        notes.append(f"rescued at step {plan.rescued_at_step}")
    if notes:
        out.append((f"costed with ({metrics.energy_model})", "; ".join(notes)))
    return out


def travel_rows(plan: Plan) -> list[tuple[str, str]]:
    """The summary's rows of how far the motion goes: the end effector's path length and
    highest point (m), each joint's travel and their total (rad, and degrees)."""
    metrics = plan.metrics
    if metrics is None or not metrics.joint_travel_rad:
        return []
    travel = zip(plan.joint_names, metrics.joint_travel_rad)
    per_joint = ", ".join(f"{name} {math.degrees(v):.0f}" for name, v in travel)
    return [
        (
            "end-effector path",
            f"{metrics.ee_path_length_m:.3f} m, highest at z = {metrics.ee_max_height_m:.3f} m",
        ),
        (
            "joint travel",
            f"{metrics.joint_travel_total_rad:.3f} rad in all (deg: {per_joint})",
        ),
    ]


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
            (
                "executed motion: clearances",
                f"{check.describe()}; the least at t = {check.time_of_min:.2f} s "
                f"({check.samples} samples)",
            )
        )
    return rows
