"""The start and goal of a MoveIt ``moveit_msgs/MotionPlanRequest`` written as YAML.

* start: ``start_state.joint_state`` (``name`` and ``position`` lists, rad); every joint
  of the robot must be named.  A non-identity ``multi_dof_joint_state`` transform (a
  robot base placed elsewhere) is refused.
* goal: ``goal_constraints[0]`` (later ones are noted and not used), either
  ``joint_constraints`` (``joint_name``, ``position`` rad; the tolerance is the smallest
  ``tolerance_above``/``tolerance_below`` given > 0, else deplan's 0.5 deg), naming
  every joint of the robot; or a pose: ``position_constraints[0]`` (the centre of its
  ``constraint_region``'s first primitive pose, m; ``link_name`` the frame that must get
  there; a zero ``target_point_offset``) and optionally ``orientation_constraints[0]``
  (``orientation``, a quaternion; tolerance the smallest ``absolute_*_axis_tolerance``).

Joints named in the YAML that the robot as deplan models it lacks (the Panda's fingers,
which deplan locks, at 0.065 m, beyond the URDF's 0.04 m) are dropped and reported
(:class:`DroppedJoint`), never silently.  Messages name the field, the value and what was
expected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.config.yaml_fields import Field
from deplan.robot import Robot

#: identity within this (m, and entries of a rotation matrix) for a multi-DOF joint's transform
IDENTITY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class DroppedJoint:
    """A joint value of the YAML that the robot model lacks: ``where`` it was (the field),
    the joint ``name`` and its ``position`` (rad or m); ``held_at``, the value deplan
    holds the joint at when the model locks it (None: the model has no such joint)."""

    where: str
    name: str
    position: float
    held_at: float | None = None

    def __str__(self) -> str:
        held = "" if self.held_at is None else f" (held at {self.held_at:g})"
        return f"{self.where}: {self.name} = {self.position:g}{held}"


@dataclass(frozen=True)
class PoseGoal:
    """A pose goal: ``link`` at ``position`` (m, base frame), optionally turned to
    ``rotation`` (3x3) within ``orientation_tolerance`` (rad); ``position_tolerance`` (m)
    from the constraint region, when it gives one."""

    link: str
    position: np.ndarray
    rotation: np.ndarray | None = None
    orientation_tolerance: float | None = None
    position_tolerance: float | None = None


@dataclass(frozen=True)
class RequestParts:
    """What a request gives: the start (rad), a joint goal (rad, with its tolerance) or a
    pose goal, the joints dropped and notes on what was not used."""

    start: np.ndarray
    goal_q: np.ndarray | None
    joint_tolerance: float | None
    pose: PoseGoal | None
    dropped: tuple[DroppedJoint, ...]
    notes: tuple[str, ...]


def joint_values(
    names: list[str], values: list[float], robot: Robot, where: Field
) -> tuple[np.ndarray, list[DroppedJoint]]:
    """The robot's configuration from ``names``/``values`` (every joint of the robot
    named once), and the joints dropped (named, but not the robot's)."""
    seen: dict[str, float] = {}
    for name, value in zip(names, values):
        if name in seen:
            where.fail(f"{where.path}: joint {name!r} is given twice")
        seen[name] = value
    missing = [j for j in robot.joint_names if j not in seen]
    if missing:
        where.fail(
            f"{where.path} lacks joint(s) {', '.join(map(repr, missing))} of robot "
            f"{robot.name!r}; expected all of {', '.join(robot.joint_names)}"
        )
    q = np.array([seen[j] for j in robot.joint_names], dtype=float)
    locks = robot.locked_joints
    dropped = [
        DroppedJoint(where.path, n, float(v), locks.get(n))
        for n, v in seen.items()
        if n not in robot.joint_names
    ]
    return q, dropped


def _start(request: Field, robot: Robot) -> tuple[np.ndarray, list[DroppedJoint]]:
    state = request.require("start_state").mapping()
    _check_multi_dof(state)
    joints = state.require("joint_state").mapping()
    names_field = joints.require("name")
    names = [n.string() for n in names_field.items()]
    values_field = joints.require("position")
    values = values_field.numbers(None, "a list of finite numbers (rad)")
    if len(values) != len(names):
        values_field.fail(
            f"{values_field.path} has {len(values)} values for {len(names)} names in "
            f"{names_field.path}; expected one per joint"
        )
    return joint_values(names, list(values), robot, joints)


def _check_multi_dof(state: Field) -> None:
    """Refuse a multi-DOF joint (a virtual base joint) that is not at the identity."""
    multi = state.get("multi_dof_joint_state", {}).mapping()
    for transform in multi.get("transforms", []).items():
        translation = transform.get("translation", [0, 0, 0]).position()
        rotation = transform.get("rotation", [0, 0, 0, 1]).rotation()
        off = max(float(np.abs(translation).max()), float(np.abs(rotation - np.eye(3)).max()))
        if off > IDENTITY_TOLERANCE:
            transform.refuse(
                "the identity: deplan plans in the robot's base frame and cannot move the base"
            )


def _joint_goal(
    constraints: Field, robot: Robot
) -> tuple[np.ndarray, float | None, list[DroppedJoint]]:
    names, values, tolerances = [], [], []
    for entry in constraints.items():
        entry.mapping({"joint_name", "position", "tolerance_above", "tolerance_below", "weight"})
        names.append(entry.require("joint_name").string())
        values.append(entry.require("position").number("rad"))
        for key in ("tolerance_above", "tolerance_below"):
            if entry.has(key):
                value = entry.get(key).number("rad")
                if value > 0:
                    tolerances.append(value)
    q, dropped = joint_values(names, values, robot, constraints)
    return q, (min(tolerances) if tolerances else None), dropped


def _pose_goal(goal: Field, frames: set[str]) -> PoseGoal:
    """The pose of ``position_constraints[0]`` and ``orientation_constraints[0]``."""
    constraint = next(goal.require("position_constraints").items(), None)
    if constraint is None:
        goal.get("position_constraints").refuse("one position constraint (or joint_constraints)")
    _check_frame(constraint, frames)
    link = constraint.require("link_name").string()
    offset = constraint.get("target_point_offset", [0, 0, 0]).position()
    if np.any(offset != 0):
        constraint.get("target_point_offset").refuse(
            "[0, 0, 0]: deplan's goal is the link frame's origin"
        )
    region = constraint.require("constraint_region").mapping()
    pose = next(region.require("primitive_poses").items(), None)
    if pose is None:
        region.get("primitive_poses").refuse("one pose, the centre of the region")
    position, _ = pose.pose()
    tolerance = _region_size(region)
    rotation, angle = None, None
    orientation = next(goal.get("orientation_constraints", []).items(), None)
    if orientation is not None:
        _check_frame(orientation, frames)
        other = orientation.require("link_name").string()
        if other != link:
            orientation.get("link_name").refuse(f"{link!r}, the position constraint's link")
        rotation = orientation.require("orientation").rotation()
        axes = [
            orientation.get(f"absolute_{a}_axis_tolerance").number("rad")
            for a in "xyz"
            if orientation.has(f"absolute_{a}_axis_tolerance")
        ]
        positive = [a for a in axes if a > 0]
        angle = min(positive) if positive else None
    return PoseGoal(link, position, rotation, angle, tolerance)


def _region_size(region: Field) -> float | None:
    """The largest distance (m) from the centre that the region's first primitive
    surely allows: a sphere's radius, a box's smallest half edge; None otherwise."""
    primitive = next(region.get("primitives", []).items(), None)
    if primitive is None:
        return None
    kind = primitive.get("type", "").data
    dims = primitive.get("dimensions", []).numbers(None, "a list of finite numbers (m)")
    reach = REGION_REACH.get(kind)
    return None if reach is None else reach(dims)


def _sphere_reach(dims: np.ndarray) -> float | None:
    return float(dims[0]) if len(dims) >= 1 and dims[0] > 0 else None


def _box_reach(dims: np.ndarray) -> float | None:
    return float(dims.min() / 2.0) if len(dims) == 3 and np.all(dims > 0) else None


#: MoveIt's primitive type (name or code) -> the distance its region surely allows (m)
REGION_REACH = {"sphere": _sphere_reach, 2: _sphere_reach, "box": _box_reach, 1: _box_reach}


def _check_frame(constraint: Field, frames: set[str]) -> None:
    frame = constraint.get("header", {}).mapping().get("frame_id", "").string().lstrip("/")
    if frame and frame not in frames:
        constraint.get("header").get("frame_id").refuse(
            f"the world or the robot's base frame ({', '.join(sorted(frames))})"
        )


def read_request(request: Field, robot: Robot, frames: set[str]) -> RequestParts:
    """The start and goal of the MotionPlanRequest ``request`` for ``robot``
    (``frames``: the ``header.frame_id`` values taken as the base frame)."""
    start, dropped = _start(request.mapping(), robot)
    goals = request.require("goal_constraints")
    count = goals.length()
    if count == 0:
        goals.refuse("at least one set of goal constraints")
    notes = [f"goal_constraints has {count} entries: only the first is used"] if count > 1 else []
    goal = goals.child(0, goals.data[0]).mapping(
        {
            "name",
            "joint_constraints",
            "position_constraints",
            "orientation_constraints",
            "visibility_constraints",
        }
    )
    has_joints = goal.has("joint_constraints") and goal.get("joint_constraints").length() > 0
    has_pose = goal.has("position_constraints") and goal.get("position_constraints").length() > 0
    if has_joints == has_pose:
        goal.fail(
            f"{goal.path} needs joint_constraints (a joint goal) or position_constraints (a "
            f"pose goal), exactly one of them"
            + (
                "; an orientation alone is not a goal"
                if goal.has("orientation_constraints")
                else ""
            )
        )
    if goal.has("visibility_constraints") and goal.get("visibility_constraints").length() > 0:
        notes.append(f"{goal.path}.visibility_constraints are not used")
    if has_joints:
        q, tolerance, more = _joint_goal(goal.get("joint_constraints"), robot)
        return RequestParts(start, q, tolerance, None, tuple(dropped + more), tuple(notes))
    pose = _pose_goal(goal, frames)
    return RequestParts(start, None, None, pose, tuple(dropped), tuple(notes))
