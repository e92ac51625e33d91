"""The ``[goal]`` table: where the end effector must end up, and optionally how it is
oriented, or the joint configuration the arm must end in.

Keys (exactly one of ``position``, ``q``, ``q_deg``):

* ``position`` (m, world frame) -- the end effector's position, the paper's goal;
* ``orientation`` (quaternion ``[x, y, z, w]``, normalised with a warning when it is
  not of unit length) or ``rpy_deg`` (roll, pitch, yaw in degrees about the fixed
  x, y, z axes: ``R = Rz(yaw) Ry(pitch) Rx(roll)``), with ``position`` only: the
  end-effector frame's orientation in the world, within ``orientation_tolerance_deg``
  (default 2 degrees, the angle of ``R_goal^T R``).  Only for arms of at least 6
  joints: with fewer, the joints position the tool and none is left to orient it;
* ``q`` (rad) or ``q_deg`` (degrees) -- a joint-space goal: the arm must end within
  ``joint_tolerance_deg`` (default 0.5 degrees) of it in every joint; its end-effector
  position (forward kinematics) is the goal position as well.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from deplan.robot import Robot

log = logging.getLogger(__name__)

GOAL_KEYS = {
    "position",
    "orientation",
    "rpy_deg",
    "orientation_tolerance_deg",
    "q",
    "q_deg",
    "joint_tolerance_deg",
}
DEFAULT_ORIENTATION_TOLERANCE_DEG = 2.0
DEFAULT_JOINT_TOLERANCE_DEG = 0.5
#: An orientation goal needs this many joints (three to place the tool, three to turn it).
ORIENTING_JOINTS = 6


@dataclass(frozen=True, eq=False)
class GoalSpec:
    """What a goal asks beyond its position (rad): the end-effector frame's rotation in
    the world (3x3) within ``orientation_tolerance``, or the final joint configuration
    ``q`` within ``joint_tolerance`` per joint."""

    rotation: np.ndarray | None = None
    orientation_tolerance: float = math.radians(DEFAULT_ORIENTATION_TOLERANCE_DEG)
    q: np.ndarray | None = None
    joint_tolerance: float = math.radians(DEFAULT_JOINT_TOLERANCE_DEG)

    @property
    def is_position_only(self) -> bool:
        return self.rotation is None and self.q is None

    def quaternion(self) -> list[float] | None:
        """The orientation as ``[x, y, z, w]`` (what the scenario and plan files hold)."""
        if self.rotation is None:
            return None
        return pin.Quaternion(self.rotation).coeffs().tolist()


def read_goal(table, robot: Robot, start_problem) -> tuple[np.ndarray, GoalSpec]:
    """``(position, spec)`` from the ``[goal]`` table ``table`` (a TableReader); refuses
    what the robot cannot do, naming the key.  ``start_problem`` checks a configuration
    like ``[start]`` does (length, finiteness, limits)."""
    given = [k for k in ("position", "q", "q_deg") if table.has(k)]
    if len(given) != 1:
        table.fail("[goal] needs exactly one of 'position' (m), 'q' (rad) or 'q_deg' (degrees)")
    if given[0] == "position":
        return table.vector("position", 3, "m"), _orientation(table, robot)
    for key in ("orientation", "rpy_deg", "orientation_tolerance_deg"):
        if table.has(key):
            table.fail(f"[goal] {key}: an orientation goes with 'position', not a joint goal")
    if given[0] == "q":
        q = table.vector("q", robot.nq, "rad")
    else:
        q = np.radians(table.vector("q_deg", robot.nq, "degrees"))
    problem = start_problem(robot, q, given[0])
    if problem is not None:
        table.fail(problem.replace("[start]", "[goal]"))
    tolerance = _tolerance(table, "joint_tolerance_deg", DEFAULT_JOINT_TOLERANCE_DEG)
    return end_effector_position(robot, q), GoalSpec(q=q, joint_tolerance=tolerance)


def _orientation(table, robot: Robot) -> GoalSpec:
    if table.has("joint_tolerance_deg"):
        table.fail("[goal] joint_tolerance_deg goes with a joint goal ('q' or 'q_deg')")
    if table.has("orientation") and table.has("rpy_deg"):
        table.fail("[goal] give 'orientation' (quaternion x, y, z, w) or 'rpy_deg', not both")
    if not (table.has("orientation") or table.has("rpy_deg")):
        if table.has("orientation_tolerance_deg"):
            table.fail("[goal] orientation_tolerance_deg needs 'orientation' or 'rpy_deg'")
        return GoalSpec()
    if robot.nq < ORIENTING_JOINTS:
        key = "orientation" if table.has("orientation") else "rpy_deg"
        table.fail(
            f"[goal] {key}: robot '{robot.name}' has {robot.nq} joints, which place its end "
            f"effector with none left to orient it (an orientation goal needs at least "
            f"{ORIENTING_JOINTS})"
        )
    if table.has("orientation"):
        quaternion = table.vector("orientation", 4, "quaternion x, y, z, w")
        norm = float(np.linalg.norm(quaternion))
        if norm < 1e-9:
            table.fail("[goal] orientation = [0, 0, 0, 0]: expected a quaternion of length 1")
        if abs(norm - 1.0) > 1e-9:
            log.warning("[goal] orientation has length %.6g: normalised to 1", norm)
        x, y, z, w = quaternion / norm
        rotation = pin.Quaternion(w, x, y, z).matrix()
    else:
        roll, pitch, yaw = np.radians(table.vector("rpy_deg", 3, "degrees"))
        rotation = pin.rpy.rpyToMatrix(roll, pitch, yaw)
    tolerance = _tolerance(table, "orientation_tolerance_deg", DEFAULT_ORIENTATION_TOLERANCE_DEG)
    return GoalSpec(rotation=np.array(rotation), orientation_tolerance=tolerance)


def _tolerance(table, key: str, default_deg: float) -> float:
    return math.radians(table.number(key, default_deg, positive=True, unit="degrees"))


def end_effector_position(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The end effector's world position (m) at ``q`` (Pinocchio)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    return data.oMf[robot.ee_frame_id].translation.copy()


def goal_table(position: np.ndarray, spec: GoalSpec) -> dict[str, Any]:
    """The ``[goal]`` table of a goal (for scenario files and the plan's scenario block)."""
    if spec.q is not None:
        return {"q": spec.q.tolist(), "joint_tolerance_deg": math.degrees(spec.joint_tolerance)}
    table: dict[str, Any] = {"position": np.asarray(position).tolist()}
    if spec.rotation is not None:
        table["orientation"] = spec.quaternion()
        table["orientation_tolerance_deg"] = math.degrees(spec.orientation_tolerance)
    return table
