"""Write a :class:`Scenario` back to a TOML scenario file (what :mod:`deplan.config.scenario` reads)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from deplan import schema
from deplan.config.scenario import Scenario
from deplan.robot import known as robots


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v) + 0.0)  # + 0.0 turns -0.0 into 0.0
    if isinstance(v, str):
        return '"' + v.replace("\\\\", "\\\\\\\\").replace('"', '\\\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} to TOML")


def _path(target: Path, folder: Path) -> str:
    try:
        return os.path.relpath(target, folder)
    except ValueError:  # another drive
        return str(target)


def scenario_to_toml(scenario: Scenario, path: str | Path, description: str = "") -> str:
    """The TOML text of ``scenario`` as a file at ``path`` (relative paths are from its folder)."""
    folder = Path(path).resolve().parent
    robot = scenario.robot
    lines = []
    if scenario.name:
        lines.append(f"name = {_value(scenario.name)}")
    if description:
        lines.append(f"description = {_value(description)}")
    lines.append("\n[robot]")
    known = robots.KNOWN_ARMS.get(robot.name)
    if known is not None and robots.resolve(robot.name)[1] == robot.urdf_path:
        lines.append(f"name = {_value(robot.name)}")
        if robot.ee_frame != known.ee_frame:
            lines.append(f"ee_frame = {_value(robot.ee_frame)}")
    else:
        lines.append(f"urdf = {_value(_path(robot.urdf_path, folder))}")
        lines.append(f"ee_frame = {_value(robot.ee_frame)}")
        if robot.package_dirs:
            lines.append(f"package_dirs = {_value([_path(d, folder) for d in robot.package_dirs])}")
        if robot.srdf_path is not None:
            lines.append(f"srdf = {_value(_path(robot.srdf_path, folder))}")
        if robot.locked_joints:
            lines.append(f"locked_joints = {_value(dict(robot.locked_joints))}")
    model = robot.model
    limits = {}
    for key, used, urdf in (
        ("lower", robot.lower, model.lowerPositionLimit),
        ("upper", robot.upper, model.upperPositionLimit),
        ("velocity", robot.velocity_limit, model.velocityLimit),
    ):
        if not np.array_equal(used, urdf):
            limits[key] = used.tolist()
    if limits:
        lines.append(f"limits = {_value(limits)}")
    for cap in robot.capsules:
        if cap.source == "scenario":
            lines += [
                "\n[[robot.capsule]]",
                f"link = {_value(cap.link)}",
                f"a = {_value(cap.a)}",
                f"b = {_value(cap.b)}",
                f"radius = {_value(cap.radius)}",
            ]
    lines += [
        "\n[start]",
        f"q = {_value(scenario.start)}  # rad",
        "\n[goal]",
        f"position = {_value(scenario.goal)}  # m",
    ]
    for obstacle in scenario.obstacles:
        lines += [
            "\n[[obstacle]]",
            f"center = {_value(obstacle.center)}",
            f"velocity = {_value(obstacle.velocity)}",
            f"radius = {_value(obstacle.radius)}",
        ]
    planner = schema.to_table(scenario.options)
    tables = {k: planner.pop(k) for k in [k for k, v in planner.items() if isinstance(v, dict)]}
    lines.append("\n[planner]")
    lines += [f"{key} = {_value(value)}" for key, value in planner.items()]
    for name, values in tables.items():
        lines.append(f"\n[planner.{name}]")
        lines += [f"{key} = {_value(value)}" for key, value in values.items()]
    return "\n".join(lines) + "\n"


def write_scenario(scenario: Scenario, path: str | Path, description: str = "") -> Path:
    path = Path(path)
    path.write_text(scenario_to_toml(scenario, path, description))
    return path
