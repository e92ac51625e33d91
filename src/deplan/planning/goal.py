"""Goal errors: position, orientation and joint-space goals
(:mod:`deplan.config.goal`).

* position error ``|x_goal - x_ee|`` (m);
* orientation error, the angle of ``R_goal^T R_ee`` (rad): ``arccos((tr - 1) / 2)``;
* joint error ``max_j |q_j - q_goal_j|`` (rad).

A goal is met when the position error is within ``goal_tolerance`` and, where asked,
the orientation or joint error within its own tolerance.  An orientation goal's
reachability is a pose IK (:func:`deplan.planning.ik.solve_pose_ik_batch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.config.goal import GoalSpec
from deplan.planning.ik import PoseKinematics, pose_kinematics, solve_pose_ik_batch
from deplan.robot import Robot


@dataclass(frozen=True)
class GoalErrors:
    """How far a configuration is from a goal: position (m), orientation and joint (rad,
    None when the goal does not ask)."""

    position: float
    orientation: float | None = None
    joint: float | None = None

    def met(self, tolerance: float, spec: GoalSpec) -> bool:
        if self.position > tolerance:
            return False
        if self.orientation is not None and self.orientation > spec.orientation_tolerance:
            return False
        return not (self.joint is not None and self.joint > spec.joint_tolerance)

    def describe(self) -> str:
        """E.g. ``1.20 mm, 0.8 deg`` (position, then orientation or joint error)."""
        text = f"{self.position * 1000:.2f} mm"
        if self.orientation is not None:
            text += f", {math.degrees(self.orientation):.2f} deg off in orientation"
        if self.joint is not None:
            text += f", {math.degrees(self.joint):.2f} deg off in joint space"
        return text


def rotation_angles(R_goal: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The angles (rad) of ``R_goal^T R`` for rotations ``R`` ``(..., 3, 3)``."""
    trace = np.einsum("ij,...ij->...", R_goal, R)
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


def goal_errors(robot: Robot, position: np.ndarray, spec: GoalSpec, q: np.ndarray) -> GoalErrors:
    """The errors of configuration ``q`` (rad) against the goal (Pinocchio)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    frame = data.oMf[robot.ee_frame_id]
    error = float(np.linalg.norm(frame.translation - position))
    orientation = joint = None
    if spec.rotation is not None:
        orientation = float(rotation_angles(spec.rotation, frame.rotation))
    if spec.q is not None:
        joint = float(np.abs(np.asarray(q) - spec.q).max())
    return GoalErrors(error, orientation, joint)


def orientation_reach(
    scenario, q0: np.ndarray, rng: np.random.Generator, starts: int = 24
) -> float:
    """The smallest orientation error (rad) pose IK reaches for the scenario's goal from
    ``q0`` and ``starts`` random configurations (position within tolerance), inf if none."""
    robot, spec = scenario.robot, scenario.goal_spec
    kinematics = pose_kinematics(robot)
    Q0 = np.vstack([q0, rng.uniform(robot.lower, robot.upper, (starts, robot.nq))])
    tolerance = scenario.options.goal_tolerance * 0.1
    _, errors, angles = solve_pose_ik_batch(
        kinematics,
        scenario.goal,
        spec.rotation,
        Q0,
        robot.lower,
        robot.upper,
        100,
        tolerance,
        spec.orientation_tolerance * 0.1,
    )
    placed = errors <= scenario.options.goal_tolerance
    return float(angles[placed].min()) if placed.any() else math.inf


def goal_term(kinematics: PoseKinematics, spec: GoalSpec):
    """The greedy cost's extra goal term (dimensionless, 0 at the goal): the orientation
    error over pi, or the largest joint error over pi; None for a position goal."""
    if spec.rotation is not None:
        return lambda Q: rotation_angles(spec.rotation, kinematics.rotations(Q)) / math.pi
    if spec.q is not None:
        return lambda Q: np.abs(np.asarray(Q) - spec.q).max(axis=1) / math.pi
    return None
