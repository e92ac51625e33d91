"""The files ``deplan plan`` writes: the plan JSON (``--out``), the waypoints CSV
(``--csv``), the executed motion (``--trajectory``, ``--trajectory-csv`` at ``--rate``),
the offline HTML (``--html``) and the figures (``--plots``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from deplan.config.scenario import Scenario
    from deplan.planning.result import Plan


def write_outputs(scenario: Scenario, result: Plan, args: argparse.Namespace) -> dict[str, Path]:
    """Write every file ``args`` asks for; the figures written, by name."""
    from deplan.io.plan_writer import write_plan_csv, write_plan_json

    margin = scenario.options.cost.safety_margin
    if args.out:
        write_plan_json(result, args.out)
    if args.csv:
        write_plan_csv(result, args.csv)
    write_trajectory(result, args)
    if args.html:
        from deplan.viewer import write_html

        name = scenario.name or (args.scenario or args.replay).stem
        write_html(result, args.html, collision=args.collision, margin=margin, name=name)
    figures = {}
    if args.plots:
        from deplan.plots import write_plots

        figures = write_plots(result, args.plots, margin=margin)
    return figures


def write_trajectory(plan: Plan, args: argparse.Namespace) -> None:
    """``--trajectory`` and ``--trajectory-csv``: the executed motion at ``--rate``."""
    if args.trajectory is None and args.trajectory_csv is None:
        return
    from deplan.io.plan_writer import write_trajectory_csv
    from deplan.io.trajectory_export import write_joint_trajectory
    from deplan.motion.trajectory import executed_motion

    motion = plan.trajectory
    if motion is None:
        print(
            "deplan: no executed motion within the limits: no trajectory written", file=sys.stderr
        )
        return
    if motion.rate_hz != args.rate:
        motion = executed_motion(plan.robot, plan.q, plan.dt, args.rate, plan.time_scale)
    if args.trajectory is not None:
        write_joint_trajectory(motion, plan.joint_names, args.trajectory)
    if args.trajectory_csv is not None:
        write_trajectory_csv(motion, plan.joint_names, args.trajectory_csv)
