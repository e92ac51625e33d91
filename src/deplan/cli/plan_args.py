"""The arguments of ``deplan plan``: declared (:func:`add_arguments`), their output paths
checked before planning (:func:`check_outputs`), and the ``[planner]`` options they
override applied to a scenario (:func:`with_overrides`)."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING

from deplan.cli.common import backend_names, check_output_dir, check_output_file, method_names
from deplan.cli.live_view import add_viewer_arguments
from deplan.config.methods import ENERGY_MODELS
from deplan.errors import DeplanError

if TYPE_CHECKING:
    from deplan.config.scenario import Scenario

#: the ``[planner]`` options a flag of the same name (``--max-steps`` is ``max_steps``)
#: overrides
OVERRIDDEN = ("backend", "seed", "max_steps", "method", "time_limit", "duration", "max_duration")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, nargs="?", help="scenario TOML file")
    p.add_argument(
        "--replay",
        type=Path,
        metavar="PLAN",
        help="plan again the scenario and options a plan JSON records (instead of SCENARIO)",
    )
    add_moveit_arguments(p)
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
        "--duration",
        type=float,
        metavar="SECONDS",
        help="override [planner] duration: the motion lasts exactly this long (s)",
    )
    p.add_argument(
        "--max-duration",
        type=float,
        metavar="SECONDS",
        help="override [planner] max_duration: the motion lasts at most this long (s)",
    )
    p.add_argument(
        "--energy",
        choices=ENERGY_MODELS,
        help="override [planner.cost] energy",
    )
    p.add_argument(
        "--time-limit", type=float, metavar="SECONDS", help="override [planner] time_limit (s)"
    )
    p.add_argument(
        "--safety-margin",
        type=float,
        metavar="METRES",
        help="override [planner.cost] safety_margin (m)",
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


def add_moveit_arguments(p: argparse.ArgumentParser) -> None:
    """The MoveIt problem files that may stand for SCENARIO (:mod:`deplan.config.moveit_reader`)."""
    p.add_argument(
        "--moveit-scene",
        type=Path,
        metavar="SCENE.yaml",
        help="plan a MoveIt PlanningScene YAML (with --moveit-request, instead of SCENARIO)",
    )
    p.add_argument(
        "--moveit-request",
        type=Path,
        metavar="REQUEST.yaml",
        help="the MoveIt MotionPlanRequest YAML: start state and goal constraints",
    )
    p.add_argument(
        "--robot",
        metavar="NAME",
        help="with the MoveIt files: the known arm (default: the scene's robot_model_name)",
    )
    p.add_argument(
        "--moveit-floor",
        action="store_true",
        help="with the MoveIt files: add the floor plane z = 0 (default: none)",
    )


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


def with_overrides(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """``scenario`` with the ``[planner]`` options that ``args`` override (``--energy`` and
    ``--safety-margin`` set ``[planner.cost] energy`` and ``safety_margin``); the options
    validate the values."""
    overrides = {key: getattr(args, key) for key in OVERRIDDEN if getattr(args, key) is not None}
    cost = {}
    if args.energy is not None:
        cost["energy"] = args.energy
    if args.safety_margin is not None:
        cost["safety_margin"] = args.safety_margin
    if cost:
        overrides["cost"] = dataclasses.replace(scenario.options.cost, **cost)
    return scenario.with_options(**overrides) if overrides else scenario
