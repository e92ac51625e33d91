"""Inverse kinematics for the planners: thin wrappers over deplan's one compiled IK.

Every IK here is :func:`deplan.kernel.ik.dls_rows`, damped least squares within the
joint limits from many starts at once, ``dq = J^T (J J^T + lambda^2 I)^-1 e`` at most
``MAX_STEP`` rad per joint (its module docstring): position IK is its 3-row case, pose IK
(position and orientation, :func:`solve_pose_ik_batch`) its 6-row case.

* :func:`solve_ik_batch`, :func:`solve_ik` -- position IK from many starts, from one;
* :func:`ik_solutions` -- the goal's distinct branches (elbow up or down, base turned
  the other way) from the start and random starts, nearest the start first;
* :func:`closest_configuration` answers "is the goal within reach?" for any backend: a
  global DE search over the whole joint box for ``min_q ||x_ee(q) - x_goal||``, polished
  by the same IK from DE's best (kept when it gets closer); the planner uses it to say
  ``goal_unreachable`` instead of searching in vain.

Pinocchio is the oracle the compiled kinematics are tested against (``tests/test_ik.py``,
``tests/test_kernel.py``).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from deplan.backends.base import Backend
from deplan.kernel import Kernel
from deplan.kernel import ik as compiled
from deplan.optimize import de
from deplan.robot import Robot

TOLERANCE = 1e-5  # m
DAMPING = 1e-3
DISTINCT = 0.1  # rad: solutions closer than this (max over joints) count as one
MAX_STEP = compiled.MAX_STEP  # rad


@functools.lru_cache(maxsize=16)
def robot_kernel(robot: Robot) -> Kernel:
    """The compiled kernel of ``robot`` (one per robot object, kept for reuse)."""
    return Kernel.for_robot(robot)


class PoseKinematics:
    """The end-effector frame of a :class:`deplan.kernel.Kernel`: its joint, offset (m)
    and rotation on that joint, and its world rotations."""

    def __init__(self, kernel: Kernel, robot: Robot) -> None:
        self.kernel = kernel
        frame = robot.model.frames[robot.ee_frame_id]
        self.joint = int(frame.parentJoint)
        self.offset = np.ascontiguousarray(frame.placement.translation, dtype=float)
        self.frame_rotation = np.ascontiguousarray(frame.placement.rotation, dtype=float)

    def rotations(self, Q: np.ndarray) -> np.ndarray:
        """World rotations of the end-effector frame ``(N, 3, 3)``."""
        R, _ = self.kernel.joint_placements(Q)
        return R[:, self.joint] @ self.frame_rotation


def pose_kinematics(robot: Robot) -> PoseKinematics:
    """:class:`PoseKinematics` of ``robot`` on its compiled kernel."""
    return PoseKinematics(robot_kernel(robot), robot)


def solve_ik_batch(
    kinematics: PoseKinematics,
    goal: np.ndarray,
    Q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 200,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """Position IK from every row of ``Q0`` (rad, clipped to the limits) at once:
    ``(Q, errors)``, errors (m) as last measured; each row stops once within ``tolerance``
    (:func:`solve_pose_ik_batch` without a rotation)."""
    Q, errors, _ = solve_pose_ik_batch(
        kinematics, goal, None, Q0, lower, upper, iterations, tolerance, math.inf
    )
    return Q, errors


def solve_pose_ik_batch(
    kinematics: PoseKinematics,
    position: np.ndarray,
    rotation: np.ndarray | None,
    Q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tolerance: float,
    angle_tolerance: float,
    weight: float = 1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose IK from every row of ``Q0``: ``(Q, position errors (m), angles (rad))``, each
    row stopping once within both tolerances (errors as last measured).  The orientation
    rows ``log3(R_goal R^T)`` (rad) weigh ``weight`` (m/rad) against the position rows; with
    ``weight = 0`` and ``angle_tolerance = inf`` this is position IK, which ``rotation =
    None`` solves as the 3-row case (angles then inf)."""
    Q = np.clip(np.array(Q0, dtype=float, order="C"), lower, upper)
    errors, angles = np.full(len(Q), np.inf), np.full(len(Q), np.inf)
    rows = 3 if rotation is None else 6
    compiled.dls_rows(
        kinematics.kernel.tree.kin,
        kinematics.joint,
        kinematics.offset,
        kinematics.frame_rotation,
        np.ascontiguousarray(position, dtype=float),
        np.eye(3) if rotation is None else np.ascontiguousarray(rotation, dtype=float),
        rows,
        float(weight),
        Q,
        np.ascontiguousarray(lower, dtype=float),
        np.ascontiguousarray(upper, dtype=float),
        int(iterations),
        float(tolerance),
        float(angle_tolerance),
        DAMPING,
        errors,
        angles,
    )
    return Q, errors, angles


def solve_ik(
    robot: Robot,
    goal: np.ndarray,
    q0: np.ndarray,
    iterations: int = 200,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, float]:
    """``(q, error)``: position IK from the one start ``q0`` (rad), error (m) as last
    measured (:func:`solve_ik_batch` of one row)."""
    Q, errors = solve_ik_batch(
        pose_kinematics(robot),
        goal,
        np.asarray(q0, dtype=float)[None],
        robot.lower,
        robot.upper,
        iterations,
        tolerance,
    )
    return Q[0], float(errors[0])


def ik_solutions(
    robot: Robot,
    goal: np.ndarray,
    start: np.ndarray,
    rng: np.random.Generator,
    restarts: int = 24,
    tolerance: float = TOLERANCE,
) -> list[np.ndarray]:
    """Distinct configurations within limits that put the end effector on ``goal``,
    from the start and ``restarts`` random starts, solved at once
    (:func:`solve_ik_batch`); nearest ``start`` first."""
    start = np.asarray(start, dtype=float)
    starts = np.vstack([start[None], rng.uniform(robot.lower, robot.upper, (restarts, robot.nq))])
    Q, errors = solve_ik_batch(
        pose_kinematics(robot), goal, starts, robot.lower, robot.upper, tolerance=tolerance
    )
    found = distinct_rows(Q[errors < tolerance])
    return sorted(found, key=lambda q: float(np.abs(q - start).max()))


def distinct_rows(rows: np.ndarray, known: list[np.ndarray] | tuple = ()) -> list[np.ndarray]:
    """``known``, then each row of ``rows (n, nq)`` in order that is more than
    :data:`DISTINCT` rad (on some joint) from every configuration kept before it."""
    kept = list(known)
    rows = np.asarray(rows, dtype=float)
    if not len(rows):
        return kept
    held = np.empty((len(kept) + len(rows), rows.shape[1]))
    if kept:
        held[: len(kept)] = kept
    count = len(kept)
    for q in rows:
        if count == 0 or np.abs(held[:count] - q).max(axis=1).min() > DISTINCT:
            held[count] = q
            count += 1
            kept.append(q)
    return kept


SEARCH = de.DEOptions(population=60, generations=150, cr=0.9, f=0.6)


def closest_configuration(
    backend: Backend,
    goal: np.ndarray,
    rng: np.random.Generator,
    iterations: int = 40,
) -> tuple[np.ndarray, float]:
    """Return ``(q, error)``: the configuration within limits nearest ``goal``, its distance
    (m, by ``backend``): DE's best over the joint box, polished by ``iterations`` steps of
    position IK when that gets closer."""
    robot = backend.robot
    goal = np.asarray(goal, dtype=float)

    def distance(Q: np.ndarray) -> np.ndarray:
        return np.linalg.norm(backend.ee_position(Q) - goal, axis=1)

    result = de.minimize(distance, robot.lower, robot.upper, rng, SEARCH)
    Q, _ = solve_ik_batch(
        pose_kinematics(robot), goal, result.x[None], robot.lower, robot.upper, iterations, 1e-12
    )
    polished = float(distance(Q)[0])
    if polished < result.fun:
        return Q[0], polished
    return np.asarray(result.x, dtype=float), float(result.fun)
