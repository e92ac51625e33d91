"""Write a :class:`Scenario` back as a scenario: a dict of the TOML schema, or TOML text.

:func:`scenario_to_dict` gives the same tables and keys a scenario file holds (what
:func:`deplan.config.scenario.parse_scenario` reads); the plan JSON's ``scenario`` and
``planner`` blocks are made from it, and :func:`scenario_to_toml` prints it as TOML.
The ``[online]`` table is written as read, and only when it holds something.
The robot is referred to by name where it is a known arm loaded as such, else by its
URDF path relative to the target folder.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from deplan import schema
from deplan.config.goal import goal_table
from deplan.config.obstacle_reader import obstacle_table
from deplan.config.scenario import Scenario
from deplan.config.world_reader import world_table
from deplan.robot import known as robots


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v) + 0.0)  # + 0.0 turns -0.0 into 0.0
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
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


def robot_table(robot, folder: Path) -> dict[str, Any]:
    """The ``[robot]`` table of ``robot``, paths relative to ``folder``."""
    out: dict[str, Any] = {}
    known = robots.KNOWN_ARMS.get(robot.name)
    if known is not None and robots.resolve(robot.name)[1] == robot.urdf_path:
        out["name"] = robot.name
        if robot.ee_frame != known.ee_frame:
            out["ee_frame"] = robot.ee_frame
        extra_locks = {  # locks the arm lacks, or holds at another value
            k: v for k, v in robot.locked_joints.items() if known.locked_joints.get(k) != v
        }
        if extra_locks:
            out["locked_joints"] = extra_locks
    else:
        out["urdf"] = _path(robot.urdf_path, folder)
        out["ee_frame"] = robot.ee_frame
        if robot.package_dirs:
            out["package_dirs"] = [_path(d, folder) for d in robot.package_dirs]
        if robot.srdf_path is not None:
            out["srdf"] = _path(robot.srdf_path, folder)
        if robot.locked_joints:
            out["locked_joints"] = dict(robot.locked_joints)
    if not robot.self_collision:
        out["self_collision"] = False
    if robot.collision_model != robots.default_collision_model(out.get("name")):
        out["collision_model"] = robot.collision_model
    model = robot.model
    limits = {}
    for key, used, urdf in (
        ("lower", robot.lower, model.lowerPositionLimit),
        ("upper", robot.upper, model.upperPositionLimit),
        ("velocity", robot.velocity_limit, model.velocityLimit),
    ):
        if not np.array_equal(used, urdf):
            limits[key] = used.tolist()
    default = robots.default_acceleration(out.get("name"), robot.nq)
    default = np.full(robot.nq, np.inf) if default is None else np.asarray(default)
    if not np.array_equal(robot.acceleration_limit, default):
        limits["acceleration"] = robot.acceleration_limit.tolist()
    if limits:
        out["limits"] = limits
    capsules = [
        {"link": c.link, "a": c.a.tolist(), "b": c.b.tolist(), "radius": c.radius}
        for c in robot.capsules
        if c.source == "scenario"
    ]
    if capsules:
        out["capsule"] = capsules
    drive = drive_table(robot, out.get("name"))
    if drive:
        out["drive"] = drive
    return out


def drive_table(robot, name: str | None) -> dict[str, Any]:
    """The ``[robot.drive]`` table that gives ``robot`` its drives: empty when the arm's
    name alone does (or it has none), else every parameter (SI), the regeneration policy
    and the idle power."""
    from deplan.robot.drive import PARAMETERS, resolve_drive

    drive = robot.drive
    if drive is None:
        return {}
    default = resolve_drive(name, robot.nq, None)
    mine = {key: getattr(drive, key).tolist() for key in PARAMETERS}
    if default is not None and mine == {key: getattr(default, key).tolist() for key in PARAMETERS}:
        if (default.regeneration, default.idle_power) == (drive.regeneration, drive.idle_power):
            return {}
    table: dict[str, Any] = dict(mine)
    table["regeneration"] = drive.regeneration
    if drive.idle_power:
        table["idle_power"] = drive.idle_power
    return table


def scenario_to_dict(scenario: Scenario, folder: str | Path) -> dict[str, Any]:
    """``scenario`` as the tables of a scenario file kept in ``folder``."""
    folder = Path(folder).resolve()
    doc: dict[str, Any] = {}
    if scenario.name:
        doc["name"] = scenario.name
    doc["robot"] = robot_table(scenario.robot, folder)
    doc["start"] = {"q": scenario.start.tolist()}
    doc["goal"] = goal_table(scenario.goal, scenario.goal_spec)
    doc["world"] = world_table(scenario.world)
    doc["obstacle"] = [obstacle_table(o) for o in scenario.obstacles]
    if scenario.online:
        doc["online"] = dict(scenario.online)
    doc["planner"] = schema.to_table(scenario.options)
    return doc


def _table_lines(name: str, table: dict[str, Any]) -> list[str]:
    """``[name]`` with its plain keys, then its sub-tables (and arrays of tables)."""
    lines = [f"\n[{name}]"] if name else []
    nested = []
    for key, value in table.items():
        if isinstance(value, dict) and key != "limits" and key != "locked_joints":
            nested.append((f"{name}.{key}", value))
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            nested += [(f"[{name}.{key}]", item) for item in value]
        else:
            lines.append(f"{key} = {_value(value)}")
    for sub, value in nested:
        if sub.startswith("["):
            lines.append(f"\n[{sub}]")
            lines += [f"{k} = {_value(v)}" for k, v in value.items()]
        else:
            lines += _table_lines(sub, value)
    return lines


def scenario_to_toml(scenario: Scenario, path: str | Path, description: str = "") -> str:
    """The TOML text of ``scenario`` as a file at ``path`` (relative paths are from its folder)."""
    doc = scenario_to_dict(scenario, Path(path).resolve().parent)
    if description:
        doc["description"] = description
    return doc_to_toml(doc)


def doc_to_toml(doc: dict[str, Any]) -> str:
    """The TOML text of a scenario's plain tables (what :meth:`Scenario.from_dict` reads):
    ``name`` and ``description`` first, then the robot, start, goal, world, obstacles,
    online and planner tables that ``doc`` has."""
    lines = [f"{key} = {_value(doc[key])}" for key in ("name", "description") if key in doc]
    for table in ("robot", "start", "goal", "world"):
        if table in doc:
            lines += _table_lines(table, doc[table])
    for obstacle in doc.get("obstacle", ()):
        lines.append("\n[[obstacle]]")
        lines += [f"{k} = {_value(v)}" for k, v in obstacle.items()]
    for table in ("online", "planner"):
        if table in doc:
            lines += _table_lines(table, doc[table])
    return "\n".join(lines) + "\n"


def write_scenario(scenario: Scenario, path: str | Path, description: str = "") -> Path:
    path = Path(path)
    path.write_text(scenario_to_toml(scenario, path, description))
    return path
