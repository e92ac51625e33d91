"""Peak velocity, acceleration and effort fractions of plans, as a table.

For each plan file: the clamped spline through its waypoints at their nominal spacing
``dt`` (the smooth motion plans carried before the executed motion existed: "spline at
dt"), and the plan's own executed motion (its ``trajectory`` block, when it has one), each
as ``max |qd| / v_max``, ``max |qdd| / a_max``, ``max |tau| / effort`` over the samples,
with the limits of the arm as loaded now (acceleration defaults included).

    python scripts/motion_limits.py PLAN.json [PLAN.json ...]
"""

from __future__ import annotations

import sys

import numpy as np

import deplan
from deplan.io.plan_view import plan_source
from deplan.motion.trajectory import executed_motion


def _fractions(robot, q: np.ndarray, dt: float) -> dict[str, float]:
    limits = (robot.velocity_limit, robot.acceleration_limit, robot.effort_limit)
    return executed_motion(robot, q, dt, scale=1.0).peak_fractions(*limits)


def _cell(fractions: dict[str, float] | None) -> str:
    if fractions is None:
        return "–"
    return " / ".join("–" if not np.isfinite(v) else f"{v:.2f}" for v in fractions.values())


def main(paths: list[str]) -> None:
    print("| plan | status | steps | duration (s) | spline at dt: v / a / effort | "
          "executed: v / a / effort | time scale |")
    print("|---|---|---:|---:|---|---|---:|")
    for path in paths:
        plan = deplan.read_plan(path)
        robot = plan_source(plan).robot()
        doc = plan.document
        block = doc.get("trajectory")
        executed = block.get("peak_fraction") if isinstance(block, dict) else None
        executed = None if executed is None else {
            k: (np.nan if v is None else float(v)) for k, v in executed.items()
        }
        print(
            f"| {path} | {plan.status} | {len(plan.q) - 1} | {plan.t[-1]:.2f} | "
            f"{_cell(_fractions(robot, plan.q, plan.dt))} | {_cell(executed)} | "
            f"{doc.get('time_scale', 1.0):.3f} |"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
