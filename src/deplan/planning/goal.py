"""Goal errors and pose IK: position, orientation and joint-space goals
(:mod:`deplan.config.goal`).

* position error ``|x_goal - x_ee|`` (m);
* orientation error, the angle of ``R_goal^T R_ee`` (rad): ``arccos((tr - 1) / 2)``;
* joint error ``max_j |q_j - q_goal_j|`` (rad).

A goal is met when the position error is within ``goal_tolerance`` and, where asked,
the orientation or joint error within its own tolerance.

:func:`solve_pose_ik_batch` is the six-dimensional damped least squares of an
orientation goal: error ``e = [x_goal - x; log3(R_goal R^T)]`` (m, rad, world axes),
Jacobian ``[J_x; J_w]`` (``J_w`` column j the world axis of joint j), step
``J^T (J J^T + lambda^2 I)^-1 e``, at most 0.5 rad per joint, clipped to the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.config.goal import GoalSpec
from deplan.robot import Robot

DAMPING = 1e-3
MAX_STEP = 0.5  # rad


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


class PoseKinematics:
    """End-effector rotations and the angular Jacobian of a :class:`deplan.kernel.Kernel`."""

    def __init__(self, kernel, robot: Robot) -> None:
        self.kernel = kernel
        frame = robot.model.frames[robot.ee_frame_id]
        self.joint = int(frame.parentJoint)
        self.frame_rotation = np.array(frame.placement.rotation)
        parents, axis, idx_q = kernel.tree.kin[0], kernel.tree.kin[3], kernel.tree.kin[4]
        chain, j = [], self.joint
        while j > 0:
            chain.append(j)
            j = int(parents[j])
        self.chain = np.array(chain, dtype=int)
        self.axis = np.asarray(axis)[self.chain]  # (k, 3) in each joint's frame
        self.columns = np.asarray(idx_q)[self.chain]

    def rotations(self, Q: np.ndarray) -> np.ndarray:
        """World rotations of the end-effector frame ``(N, 3, 3)``."""
        R, _ = self.kernel.joint_placements(Q)
        return R[:, self.joint] @ self.frame_rotation

    def angular_jacobian(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(J_w (N, 3, nq), R_ee (N, 3, 3))``: world axes of the joints moving the tool."""
        R, _ = self.kernel.joint_placements(Q)
        J = np.zeros((len(Q), 3, self.kernel.nq))
        J[:, :, self.columns] = np.einsum("nkij,kj->nik", R[:, self.chain], self.axis)
        return J, R[:, self.joint] @ self.frame_rotation


def _log3(M: np.ndarray) -> np.ndarray:
    """Rotation vectors (rad, axis x angle) of rotations ``M`` ``(N, 3, 3)``."""
    angle = np.arccos(np.clip((np.trace(M, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))
    vee = np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], 1)
    out = (
        vee * np.where(angle < 1e-8, 0.5, angle / (2.0 * np.sin(np.maximum(angle, 1e-8))))[:, None]
    )
    near_pi = angle > math.pi - 1e-3
    for n in np.flatnonzero(near_pi):  # the formula loses the axis there
        out[n] = pin.log3(M[n])
    return out


def solve_pose_ik_batch(
    kinematics: PoseKinematics,
    position: np.ndarray,
    rotation: np.ndarray,
    Q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tolerance: float,
    angle_tolerance: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose IK from every row of ``Q0``: ``(Q, position errors (m), angles (rad))``, each row
    stopping once within both tolerances (errors as last measured)."""
    kernel = kinematics.kernel
    Q = np.clip(np.array(Q0, dtype=float), lower, upper)
    errors, angles = np.full(len(Q), np.inf), np.full(len(Q), np.inf)
    active = np.arange(len(Q))
    damping = DAMPING * DAMPING * np.eye(6)
    for _ in range(iterations):
        Jw, R = kinematics.angular_jacobian(Q[active])
        e = np.concatenate(
            [position - kernel.ee_position(Q[active]), _log3(rotation @ R.transpose(0, 2, 1))], 1
        )
        errors[active] = np.linalg.norm(e[:, :3], axis=1)
        angles[active] = rotation_angles(rotation, R)
        moving = (errors[active] >= tolerance) | (angles[active] >= angle_tolerance)
        active, e, Jw = active[moving], e[moving], Jw[moving]
        if len(active) == 0:
            break
        J = np.concatenate([kernel.ee_jacobian(Q[active]), Jw], axis=1)
        JT = J.transpose(0, 2, 1)
        dq = (JT @ np.linalg.solve(J @ JT + damping, e[:, :, None]))[:, :, 0]
        step = np.abs(dq).max(axis=1)
        dq *= np.where(step > MAX_STEP, MAX_STEP / np.maximum(step, 1e-300), 1.0)[:, None]
        Q[active] = np.minimum(np.maximum(Q[active] + dq, lower), upper)
    return Q, errors, angles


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


def pose_kinematics(robot: Robot) -> PoseKinematics:
    """:class:`PoseKinematics` of ``robot`` on its compiled kernel."""
    from deplan.kernel import Kernel

    return PoseKinematics(Kernel.for_robot(robot), robot)
