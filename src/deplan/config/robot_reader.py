"""The ``[robot]`` table of a scenario: a known arm by name or a URDF file, its capsules
(``[[robot.capsule]]``, m in the link's frame) and collision model, limit overrides
(``[robot.limits]``, rad or degrees), locked joints, self-collision and drive; every key
checked."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deplan import schema
from deplan.config.drive_reader import read_drive
from deplan.config.table_reader import TableReader as _Reader
from deplan.config.table_reader import numbers as _numbers
from deplan.errors import DeplanError, ScenarioError, shown
from deplan.robot import CapsuleSpec, LimitOverrides, Robot, load_robot
from deplan.robot import known as robots

ROBOT_KEYS = {
    "name",
    "urdf",
    "ee_frame",
    "package_dirs",
    "srdf",
    "locked_joints",
    "self_collision",
    "limits",
    "capsule",
    "drive",
    "collision_model",
}
LIMIT_KEYS = {
    "lower",
    "upper",
    "velocity",
    "acceleration",
    "lower_deg",
    "upper_deg",
    "velocity_deg",
    "acceleration_deg",
}
CAPSULE_KEYS = {"link", "a", "b", "radius"}
#: the largest joint velocity (rad/s) and acceleration (rad/s^2) ``[robot.limits]`` takes:
#: ten times the fastest arm drives' (about 100 rad/s and 1e5 rad/s^2)
JOINT_RATE_BOUNDS = {"velocity": 1e3, "acceleration": 1e6}


def _limits(source: str, data: Any) -> LimitOverrides | None:
    if data is None:
        return None
    table = _Reader(source, "robot.limits", data, LIMIT_KEYS)
    values: dict[str, np.ndarray | None] = {}
    units = (("lower", "rad"), ("upper", "rad"), ("velocity", "rad/s"), ("acceleration", "rad/s^2"))
    for key, unit in units:
        if table.has(key) and table.has(f"{key}_deg"):
            table.fail(f"[robot.limits] give '{key}' ({unit}) or '{key}_deg', not both")
        if table.has(key):
            values[key] = _numbers(table, key, unit)
        elif table.has(f"{key}_deg"):
            values[key] = np.radians(_numbers(table, f"{key}_deg", "degrees"))
        else:
            values[key] = None
    for key, most in JOINT_RATE_BOUNDS.items():
        if values[key] is not None and np.any((values[key] <= 0) | (values[key] > most)):
            shown = values[key].tolist()
            table.fail(f"[robot.limits] {key} = {shown}: expected > 0, <= {most:g}")
    return LimitOverrides(**values)


def _capsules(source: str, data: Any) -> list[CapsuleSpec]:
    if not isinstance(data, list):
        raise ScenarioError(f"{source}: capsules are written as [[robot.capsule]] tables")
    specs = []
    for k, entry in enumerate(data):
        table = _Reader(source, f"robot.capsule {k + 1}", entry, CAPSULE_KEYS)
        specs.append(
            CapsuleSpec(
                link=table.string("link"),
                a=table.vector("a", 3, "m, in the link's frame"),
                b=table.vector("b", 3, "m, in the link's frame"),
                radius=table.number("radius", positive=True, unit="m"),
            )
        )
    return specs


def read_robot(source: str, data: Any, base_dir: Path) -> Robot:
    """The robot of a scenario's ``[robot]`` table (``source`` names the file in messages;
    relative paths are from ``base_dir``): a known arm by ``name`` or a ``urdf`` file, with
    its capsules, limit overrides, locked joints and drive."""
    table = _Reader(source, "robot", data, ROBOT_KEYS)
    if table.has("name") == table.has("urdf"):
        table.fail(
            "[robot] needs exactly one of 'name' (a known arm, see `deplan robots`) or "
            "'urdf' (a file)"
        )
    dirs = table.data.get("package_dirs", [])
    if not isinstance(dirs, list) or not all(isinstance(d, str) and "\x00" not in d for d in dirs):
        table.fail(f"[robot] package_dirs = {shown(dirs)}: expected a list of folder paths")
    package_dirs = [base_dir / d for d in dirs]
    locked = table.data.get("locked_joints", None)
    if locked is not None and (
        not isinstance(locked, dict)
        or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) or not schema.is_finite(v)
            for v in locked.values()
        )
    ):
        table.fail(
            f"[robot] locked_joints = {shown(locked)}: expected a table of joint = finite "
            f"value (rad)"
        )
    srdf = base_dir / table.path("srdf") if table.has("srdf") else None
    try:
        if table.has("name"):
            arm, urdf, default_srdf = robots.resolve(table.string("name"))
            ee_frame = table.string("ee_frame", arm.ee_frame)
            package_dirs += robots.package_dirs(arm)
            srdf = srdf or default_srdf
            locked = {**arm.locked_joints, **(locked or {})}
            defaults = robots.loading_defaults(arm)
        else:
            urdf = base_dir / table.path("urdf")
            ee_frame = table.string("ee_frame")
            defaults = {}
        if table.has("collision_model"):
            model = table.string("collision_model")
            if model not in robots.COLLISION_MODELS:
                table.fail(
                    f"[robot] collision_model = {shown(model)}: expected one of "
                    f"{', '.join(repr(m) for m in robots.COLLISION_MODELS)}"
                )
            defaults["collision_model"] = model
        return load_robot(
            urdf,
            ee_frame,
            package_dirs,
            srdf=srdf,
            locked_joints={k: float(v) for k, v in (locked or {}).items()},
            capsules=_capsules(source, table.data.get("capsule", [])),
            limits=_limits(source, table.data.get("limits")),
            self_collision=table.boolean("self_collision", True),
            drive=read_drive(source, table.data.get("drive")),
            **defaults,
        )
    except DeplanError as exc:
        if str(exc).startswith(source):
            raise
        raise type(exc)(f"{source}: [robot] {exc}") from None
