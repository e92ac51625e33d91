"""``deplan plan SCENARIO``: plan a scenario, print a summary, write the plan's files.

Exit status 0 when the goal was reached collision-free, 1 when planning ran but
did not reach it (``not_reached``, ``collision``), 2 when the scenario cannot be
planned (``start_in_collision``, ``goal_unreachable``) or is bad input.

Output paths are checked before planning.  ``--json`` prints one JSON object on stdout
(:func:`json_result`) instead of the summary; ``-q``/``--quiet`` only the one-line
result.  On a terminal a progress bar shows the greedy waypoints; otherwise a short line
goes to stderr every few seconds.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console

from deplan.cli import common
from deplan.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_NOT_REACHED,
    EXIT_OK,
    backend_names,
    check_output_dir,
    check_output_file,
    method_names,
    progress_bar,
)
from deplan.cli.live_view import add_viewer_arguments
from deplan.cli.motion_rows import duration, energy_rows, executed_rows, travel_rows
from deplan.config.methods import ENERGY_MODELS
from deplan.errors import DeplanError
from deplan.numbers import finite_or_none

if TYPE_CHECKING:
    from rich.table import Table

    from deplan.config.scenario import Scenario
    from deplan.planning.greedy import Waypoint
    from deplan.planning.result import Plan
    from deplan.viewer import LiveViewer

NAME = "plan"
HELP = "plan a scenario file"
QUIET_HELP = "print only the one-line result (and log errors only)"
BAD_INPUT_STATUSES = ("start_in_collision", "goal_unreachable")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, nargs="?", help="scenario TOML file")
    p.add_argument(
        "--replay",
        type=Path,
        metavar="PLAN",
        help="plan again the scenario and options a plan JSON records (instead of SCENARIO)",
    )
    p.add_argument("--backend", choices=backend_names(), help="override [planner] backend")
    p.add_argument("--method", choices=method_names(), help="override [planner] method")
    p.add_argument("--out", type=Path, help="write the plan JSON here")
    p.add_argument("--csv", type=Path, help="write the waypoints CSV here")
    p.add_argument(
        "--trajectory",
        type=Path,
        metavar="FILE",
        help="write the executed motion as a ROS 2 JointTrajectory (.json, or .yaml with PyYAML)",
    )
    p.add_argument(
        "--trajectory-csv", type=Path, metavar="FILE", help="write the executed motion as CSV"
    )
    p.add_argument(
        "--rate",
        type=float,
        default=125.0,
        metavar="HZ",
        help="sample rate of --trajectory and --trajectory-csv (default 125 Hz)",
    )
    p.add_argument("--seed", type=int, help="override [planner] seed")
    p.add_argument("--max-steps", type=int, help="override [planner] max_steps")
    p.add_argument(
        "--duration", type=float, metavar="SECONDS",
        help="override [planner] duration: the motion lasts exactly this long (s)",
    )
    p.add_argument(
        "--max-duration", type=float, metavar="SECONDS",
        help="override [planner] max_duration: the motion lasts at most this long (s)",
    )
    p.add_argument(
        "--energy", choices=ENERGY_MODELS, help="override [planner.cost] energy",
    )
    p.add_argument(
        "--time-limit", type=float, metavar="SECONDS", help="override [planner] time_limit (s)"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the result as one JSON object on stdout (status, steps, goal_error_m, "
        "energy_J, planning_time_s, plan_file, ...) instead of the summary",
    )
    p.add_argument("--html", type=Path, metavar="FILE", help="write the plan as offline HTML")
    p.add_argument("--plots", type=Path, metavar="DIR", help="write the plan's figures (PNG)")
    p.add_argument(
        "--view",
        action="store_true",
        help="show each waypoint in the browser as it is planned, then the plan until Ctrl-C",
    )
    add_viewer_arguments(p)


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse output paths that cannot be written, before any planning."""
    check_output_file("--out", args.out)
    check_output_file("--csv", args.csv)
    check_output_file("--trajectory", args.trajectory)
    check_output_file("--trajectory-csv", args.trajectory_csv)
    if args.trajectory is not None:
        from deplan.io.trajectory_export import export_problem

        problem = export_problem(args.trajectory)
        if problem is not None:
            raise DeplanError(problem)
    if not (math.isfinite(args.rate) and args.rate > 0):
        raise DeplanError(f"--rate {args.rate}: expected a number of Hz > 0")
    check_output_file("--html", args.html)
    check_output_dir("--plots", args.plots)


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
        ("sum |dP| potential change", f"{plan.potential_change.sum():.3f} J"),
        ("sum K kinetic energy", f"{plan.kinetic.sum():.3f} J"),
        (
            "energy proxy sum |dP| + sum K",
            f"{plan.potential_change.sum() + plan.kinetic.sum():.3f} J",
        ),
    ]
    rows += energy_rows(plan)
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
                f"{check.min_clearance * 1000:.1f} mm at t = {check.time_of_min:.2f} s "
                f"({check.samples} samples, every {check.resolution * 1000:.0f} mm of motion)"
            )
        )
        rows.append(("min clearance", clearance))
    rows += executed_rows(plan)
    rows += [
        ("planning time", f"{plan.planning_time_s:.3f} s"),
        ("evaluations", f"{plan.evaluations:,} ({plan.evaluations_per_second:,.0f} /s)"),
    ]
    for key, value in rows:
        table.add_row(key, value)
    return table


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


def run(args: argparse.Namespace, console: Console) -> int:
    check_outputs(args)
    if args.json:  # stdout holds the JSON object only; anything else goes to stderr
        console = Console(file=sys.stderr, width=console.width)
    scenario = _scenario(args)
    overrides = {
        key: value
        for key, value in (
            ("backend", args.backend),
            ("seed", args.seed),
            ("max_steps", args.max_steps),
            ("method", args.method),
            ("time_limit", args.time_limit),
            ("duration", args.duration),
            ("max_duration", args.max_duration),
        )
        if value is not None
    }
    if args.energy is not None:
        overrides["cost"] = dataclasses.replace(scenario.options.cost, energy=args.energy)
    if overrides:
        scenario = scenario.with_options(**overrides)
    with ExitStack() as stack:
        viewer, watch = None, None
        if args.view:
            from deplan.cli.live_view import announce, start_viewer, stop_on_sigterm

            stack.enter_context(stop_on_sigterm())
            viewer = start_viewer(args)
            stack.callback(viewer.close)
            watch = viewer.watch(scenario)
            announce(viewer, args, console)
        result = _plan(scenario, args, console, watch)
        return _report(scenario, result, args, console, viewer)


def _scenario(args: argparse.Namespace) -> Scenario:
    """The scenario file given, or the scenario a plan file records (``--replay``)."""
    from deplan.config.scenario import load_scenario, scenario_of_plan
    from deplan.errors import ScenarioError
    from deplan.io.plan_file import read_plan

    if (args.scenario is None) == (args.replay is None):
        raise ScenarioError("give a scenario file or --replay PLAN (one of them)")
    if args.replay is not None:
        plan_file = read_plan(args.replay)
        return scenario_of_plan(plan_file.document, plan_file.path)
    return load_scenario(args.scenario)


def _plan(
    scenario: Scenario,
    args: argparse.Namespace,
    console: Console,
    watch: Callable[[Waypoint], None] | None,
) -> Plan:
    """Run the planner; ``watch`` sees each waypoint.  Progress: none with ``--quiet``, a
    rich bar on a terminal, else a line on stderr every few seconds."""
    from deplan.planning import plan as run_planner

    opts = scenario.options
    if args.quiet:
        return run_planner(scenario, on_waypoint=watch)
    if args.json or not console.is_terminal:
        lines = common.ProgressLines("planning")

        def log(wp: Waypoint) -> None:
            lines.update(f"step {wp.index}/{opts.max_steps}, {wp.goal_error * 1000:.1f} mm to go")
            if watch is not None:
                watch(wp)

        return run_planner(scenario, on_waypoint=log, on_progress=lines.update)
    with progress_bar("planning", console) as progress:
        task = progress.add_task("", total=opts.max_steps)

        def report(wp) -> None:
            progress.update(
                task,
                completed=wp.index,
                description=f"step {wp.index}: {wp.goal_error * 1000:.1f} mm to go",
            )
            if watch is not None:
                watch(wp)

        def phase(message: str) -> None:
            progress.update(task, description=message)

        return run_planner(scenario, on_waypoint=report, on_progress=phase)


def _write_trajectory(plan: Plan, args: argparse.Namespace) -> None:
    """``--trajectory`` and ``--trajectory-csv``: the executed motion at ``--rate``."""
    if args.trajectory is None and args.trajectory_csv is None:
        return
    from deplan.io.plan_file import write_trajectory_csv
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


def _report(
    scenario: Scenario,
    result: Plan,
    args: argparse.Namespace,
    console: Console,
    viewer: LiveViewer | None,
) -> int:
    """Write the plan's files, print the summary, show it in ``viewer``; the exit status."""
    from deplan.io.plan_file import write_plan_csv, write_plan_json

    margin = scenario.options.cost.safety_margin
    if args.out:
        write_plan_json(result, args.out)
    if args.csv:
        write_plan_csv(result, args.csv)
    _write_trajectory(result, args)
    if args.html:
        from deplan.viewer import write_html

        name = scenario.name or (args.scenario or args.replay).stem
        write_html(result, args.html, collision=args.collision, margin=margin, name=name)
    figures = {}
    if args.plots:
        from deplan.plots import write_plots

        figures = write_plots(result, args.plots, margin=margin)
    if args.json:
        print(json.dumps(json_result(result, args), allow_nan=False))
    elif not args.quiet:
        console.print(summary_table(result))
        for label, path in (("plan", args.out), ("csv", args.csv), ("html", args.html)):
            if path:
                console.print(f"wrote {label}: {path}")
        for path in figures.values():
            console.print(f"wrote figure: {path}", soft_wrap=True)
    line = f"deplan: {result.status}: {result.message}"
    if result.status in BAD_INPUT_STATUSES:
        print(line, file=sys.stderr)
        code = EXIT_BAD_INPUT
    else:
        if not args.json:
            print(line)
        code = EXIT_OK if result.reached else EXIT_NOT_REACHED
    if viewer is not None:
        from deplan.cli.live_view import serve_until_interrupted

        viewer.show_plan(result, margin=margin)
        serve_until_interrupted(viewer, console)
    return code
