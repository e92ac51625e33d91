"""Position inverse kinematics with Pinocchio: damped least squares within joint limits.

Each iteration solves ``dq = J^T (J J^T + lambda^2 I)^-1 e`` for the end
effector's position error ``e`` (``J``: the translational rows of the frame
Jacobian in the world-aligned frame), steps, and clips to the joint limits.
Several starts find the goal's different branches (elbow up or down, base
turned the other way); :func:`ik_solutions` returns the distinct ones,
nearest the start configuration first.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from deplan.robot import Robot

TOLERANCE = 1e-5  # m
DAMPING = 1e-3
DISTINCT = 0.1  # rad: solutions closer than this (max over joints) count as one


def solve_ik(
    robot: Robot,
    goal: np.ndarray,
    q0: np.ndarray,
    iterations: int = 200,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, float]:
    """``(q, error)`` from damped least squares started at ``q0``; error in m."""
    model, data, fid = robot.model, robot.model.createData(), robot.ee_frame_id
    q = np.clip(np.asarray(q0, dtype=float), robot.lower, robot.upper)
    goal = np.asarray(goal, dtype=float)
    error = np.inf
    for _ in range(iterations):
        pin.framesForwardKinematics(model, data, q)
        e = goal - data.oMf[fid].translation
        error = float(np.linalg.norm(e))
        if error < tolerance:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        dq = J.T @ np.linalg.solve(J @ J.T + DAMPING**2 * np.eye(3), e)
        step = np.abs(dq).max()
        if step > 0.5:  # keep steps small where the linearisation holds
            dq *= 0.5 / step
        q = np.clip(q + dq, robot.lower, robot.upper)
    return q, error


def ik_solutions(
    robot: Robot,
    goal: np.ndarray,
    start: np.ndarray,
    rng: np.random.Generator,
    restarts: int = 24,
    tolerance: float = TOLERANCE,
) -> list[np.ndarray]:
    """Distinct configurations within limits that put the end effector on ``goal``,
    from the start and ``restarts`` random starts; nearest ``start`` first."""
    starts = [np.asarray(start, dtype=float)]
    starts += list(rng.uniform(robot.lower, robot.upper, (restarts, robot.nq)))
    found: list[np.ndarray] = []
    for q0 in starts:
        q, error = solve_ik(robot, goal, q0, tolerance=tolerance)
        if error < tolerance and all(np.abs(q - other).max() > DISTINCT for other in found):
            found.append(q)
    return sorted(found, key=lambda q: float(np.abs(q - start).max()))
