"""``deplan robots [NAME] [--capsules] [--drive]``: the arms known by name, or one of them.

The list reads each arm's URDF as XML (:func:`deplan.robot.known.joint_count`): no
Pinocchio, no meshes.  Showing one arm loads it, capsules and all; ``--drive`` adds its
motor and gearbox parameters (:mod:`deplan.robot.drive_defaults`) with their sources.
"""

from __future__ import annotations

import argparse
import math

from rich.console import Console
from rich.table import Table

from deplan.errors import DeplanError

NAME = "robots"
HELP = "list the arms known by name, or show one"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", nargs="?", help="a known arm, e.g. ur5")
    p.add_argument("--capsules", action="store_true", help="print the arm's collision capsules")
    p.add_argument(
        "--drive",
        action="store_true",
        help="print the arm's drive (motor and gearbox) parameters and their sources",
    )


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.robot import known as robots

    if args.name is None:
        for flag in ("capsules", "drive"):
            if getattr(args, flag):
                raise DeplanError(f"--{flag} needs a robot name, e.g. deplan robots ur5 --{flag}")
        table = Table(title="arms known by name (\\[robot] name = ...)", title_justify="left")
        for column in ("name", "joints", "ee_frame", "locked joints", "description"):
            table.add_column(column)
        folders = {}
        for name, arm in robots.KNOWN_ARMS.items():
            locked = ", ".join(f"{k} = {v:g}" for k, v in arm.locked_joints.items()) or "-"
            table.add_row(
                name, str(robots.joint_count(name)), arm.ee_frame, locked, arm.description
            )
            folders.setdefault(arm.source, robots.arm_dir(arm))
        console.print(table)
        for source, folder in folders.items():
            console.print(f"URDFs of {source} from {folder}", soft_wrap=True)
        return 0
    from deplan.robot.loading import load_known

    arm, robot = load_known(args.name)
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
    if args.drive:
        _print_drive(console, arm.name)
    return 0


def _print_drive(console: Console, name: str) -> None:
    """The drive parameters of the known arm ``name``, one column per joint, then every
    field's source with ``(estimate)`` after the estimated ones."""
    from deplan.robot.drive_defaults import (
        FIELD_INFO,
        JOINT_FIELDS,
        SOURCED_FIELDS,
        drive_defaults,
    )

    drive = drive_defaults(name)
    if drive is None:
        console.print(f"{name}: no drive parameters known")
        return
    table = Table(title="drive parameters (per joint, SI units)", title_justify="left")
    for column in ("parameter", "unit", *(f"j{i + 1}" for i in range(drive.joints))):
        table.add_column(column)
    rows = [(f, *FIELD_INFO[f][:2], getattr(drive, f)) for f in JOINT_FIELDS]
    rows.insert(4, ("reflected_inertia", "N^2 J_m", "kg m^2", drive.reflected_inertia))
    for field, symbol, unit, values in rows:
        named = "rotor_inertia" if field == "reflected_inertia" else field
        mark = " *" if drive.is_estimated(named) else ""
        table.add_row(f"{symbol} {field}{mark}", unit, *(f"{v:.4g}" for v in values))
    console.print(table)
    idle = " (estimate)" if drive.is_estimated("idle_power") else ""
    console.print(
        f"typical controller idle power (whole arm): {drive.idle_power:g} W{idle}, counted "
        f"only with [robot.drive] idle_power = W; * = estimate"
    )
    console.print("[bold]sources[/bold]")
    for field in SOURCED_FIELDS:
        text = drive.sources[field]
        mark = " (estimate)" if drive.is_estimated(field) else ""
        console.print(f"- {field}{mark}: {text}", soft_wrap=True, markup=False, highlight=False)


def _vec(v) -> str:
    return " ".join(f"{x:+.3f}" for x in v)
