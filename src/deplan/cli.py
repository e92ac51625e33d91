"""The ``deplan`` command line.

``deplan plan SCENARIO [--backend B] [--out F] [--csv F] [--seed N] [--max-steps N] [--quiet]``
``deplan robots [NAME] [--capsules]``

Exit status: 0 when the goal was reached collision-free, 1 when planning ran
but did not reach it (``not_reached``, ``collision``), 2 on bad input
(including ``start_in_collision`` and ``goal_unreachable``, which are
properties of the scenario), each with a one-line reason.
"""

from __future__ import annotations

import argparse
import logging
import math
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from deplan.errors import DeplanError
from deplan.options import BACKEND_NAMES
from deplan.plan import Plan, write_plan_csv, write_plan_json

EXIT_REACHED, EXIT_NOT_REACHED, EXIT_BAD_INPUT = 0, 1, 2
BAD_INPUT_STATUSES = ("start_in_collision", "goal_unreachable")


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors exit 2 with one line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"deplan: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="deplan", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("plan", help="plan a scenario file")
    p.add_argument("scenario", type=Path, help="scenario TOML file")
    p.add_argument("--backend", choices=BACKEND_NAMES, help="override [planner] backend")
    p.add_argument("--out", type=Path, help="write the plan JSON here")
    p.add_argument("--csv", type=Path, help="write the joint trajectory CSV here")
    p.add_argument("--seed", type=int, help="override [planner] seed")
    p.add_argument("--max-steps", type=int, help="override [planner] max_steps")
    p.add_argument("--quiet", action="store_true", help="print only the one-line result")
    r = sub.add_parser("robots", help="list the arms known by name, or show one")
    r.add_argument("name", nargs="?", help="a known arm, e.g. ur5")
    r.add_argument("--capsules", action="store_true", help="print the arm's collision capsules")
    return parser


def summary_table(plan: Plan) -> Table:
    """The human summary of a plan (SI units, labelled)."""
    table = Table(title=f"deplan: {plan.status}", show_header=False, title_justify="left")
    table.add_column("quantity", style="bold")
    table.add_column("value")
    check = plan.path_check
    rows = [
        ("status", plan.status),
        ("backend / obstacle model", f"{plan.backend} / {plan.obstacle_model}"),
        ("steps (motion time)", f"{plan.steps} ({plan.steps * plan.dt:.2f} s)"),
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
    rows += [
        ("planning time", f"{plan.planning_time_s:.3f} s"),
        ("evaluations", f"{plan.evaluations:,} ({plan.evaluations_per_second:,.0f} /s)"),
    ]
    for key, value in rows:
        table.add_row(key, value)
    return table


def _run_plan(args: argparse.Namespace, console: Console) -> int:
    from deplan.planner import plan as run_planner
    from deplan.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    overrides = {
        key: value
        for key, value in (
            ("backend", args.backend),
            ("seed", args.seed),
            ("max_steps", args.max_steps),
        )
        if value is not None
    }
    if overrides:
        scenario = scenario.with_options(**overrides)
    opts = scenario.options
    if args.quiet:
        result = run_planner(scenario)
    else:
        with Progress(
            TextColumn("planning"),
            BarColumn(),
            TextColumn("{task.description}"),
            TimeElapsedColumn(),
            console=console,
            transient=True,
        ) as progress:
            task = progress.add_task("", total=opts.max_steps)

            def report(wp) -> None:
                progress.update(
                    task,
                    completed=wp.index,
                    description=f"step {wp.index}: {wp.goal_error * 1000:.1f} mm to go",
                )

            result = run_planner(scenario, on_waypoint=report)
    if args.out:
        write_plan_json(result, args.out)
    if args.csv:
        write_plan_csv(result, args.csv)
    if not args.quiet:
        console.print(summary_table(result))
        for label, path in (("plan", args.out), ("csv", args.csv)):
            if path:
                console.print(f"wrote {label}: {path}")
    if result.status in BAD_INPUT_STATUSES:
        print(f"deplan: {result.status}: {result.message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"deplan: {result.status}: {result.message}")
    return EXIT_REACHED if result.reached else EXIT_NOT_REACHED


def load_known_arm(name: str):
    """Load a known arm as a scenario would (registry defaults)."""
    from deplan import robots
    from deplan.robot import load_robot

    arm, urdf, srdf = robots.resolve(name)
    return arm, load_robot(
        urdf,
        arm.ee_frame,
        [robots.package_dir()],
        srdf=srdf,
        locked_joints=arm.locked_joints,
        name=arm.name,
    )


def _run_robots(args: argparse.Namespace, console: Console) -> int:
    from deplan import robots

    if args.name is None:
        if args.capsules:
            raise DeplanError("--capsules needs a robot name, e.g. deplan robots ur5 --capsules")
        table = Table(title="arms known by name (\\[robot] name = ...)", title_justify="left")
        for column in ("name", "joints", "ee_frame", "locked joints", "description"):
            table.add_column(column)
        for name, arm in robots.KNOWN_ARMS.items():
            _, robot = load_known_arm(name)
            locked = ", ".join(f"{k} = {v:g}" for k, v in arm.locked_joints.items()) or "-"
            table.add_row(name, str(robot.nq), arm.ee_frame, locked, arm.description)
        console.print(table)
        console.print(f"URDFs from {robots.robots_dir()}", soft_wrap=True)
        return 0
    arm, robot = load_known_arm(args.name)
    console.print(
        f"[bold]{arm.name}[/bold]: {arm.description}; {robot.nq} joints, end effector "
        f"'{robot.ee_frame}', {len(robot.capsules)} capsules, "
        f"{len(robot.self_pairs)} self-collision pairs"
    )
    console.print(
        f"URDF {robot.urdf_path}" + (f"\nSRDF {robot.srdf_path}" if robot.srdf_path else "")
    )
    joints = Table(title="joints", title_justify="left")
    for column in ("joint", "lower (deg)", "upper (deg)", "velocity (deg/s)"):
        joints.add_column(column)
    for name, lo, hi, vel in zip(robot.joint_names, robot.lower, robot.upper, robot.velocity_limit):
        joints.add_row(
            name, f"{math.degrees(lo):.1f}", f"{math.degrees(hi):.1f}", f"{math.degrees(vel):.1f}"
        )
    console.print(joints)
    if args.capsules:
        caps = Table(title="capsules: segment ends a, b in the link's frame", title_justify="left")
        for column in ("link", "a (m)", "b (m)", "radius (m)", "source"):
            caps.add_column(column)
        for cap in robot.capsules:
            caps.add_row(cap.link, _vec(cap.a), _vec(cap.b), f"{cap.radius:.4f}", cap.source)
        console.print(caps)
    return 0


def _vec(v) -> str:
    return " ".join(f"{x:+.3f}" for x in v)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    logging.getLogger("numba").setLevel(logging.WARNING)
    # At least 110 columns, so tables stay readable when the output is piped.
    console = Console(width=max(110, shutil.get_terminal_size((110, 24)).columns))
    try:
        if args.command == "plan":
            return _run_plan(args, console)
        if args.command == "robots":
            return _run_robots(args, console)
    except DeplanError as exc:
        print(f"deplan: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"deplan: error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    parser.error(f"unknown command {args.command!r}")
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
