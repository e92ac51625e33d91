"""Position inverse kinematics with Pinocchio: damped least squares within joint limits.

Each iteration solves ``dq = J^T (J J^T + lambda^2 I)^-1 e`` for the end
effector's position error ``e`` (``J``: the translational rows of the frame
Jacobian in the world-aligned frame), steps, and clips to the joint limits.
Several starts find the goal's different branches (elbow up or down, base
turned the other way); :func:`ik_solutions` returns the distinct ones,
nearest the start configuration first.

:func:`closest_configuration` answers "is the goal within reach?" for any backend: a
global DE search over the whole joint box for ``min_q ||x_ee(q) - x_goal||``, then a
damped least-squares (Levenberg-Marquardt) polish with a finite-difference Jacobian;
the planner uses it to say ``goal_unreachable`` instead of searching in vain.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pinocchio as pin

from deplan.backends.base import Backend
from deplan.optimize import de
from deplan.robot import Robot

TOLERANCE = 1e-5  # m
DAMPING = 1e-3
DISTINCT = 0.1  # rad: solutions closer than this (max over joints) count as one


@numba.njit(cache=True)
def _dls_step(J, e, damping):
    """``J^T (J J^T + damping^2 I)^-1 e`` for a 3-row ``J``, the 3x3 solve by Cramer's rule."""
    A = J @ J.T
    for i in range(3):
        A[i, i] += damping * damping
    det = (
        A[0, 0] * (A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1])
        - A[0, 1] * (A[1, 0] * A[2, 2] - A[1, 2] * A[2, 0])
        + A[0, 2] * (A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0])
    )
    y = np.empty(3)
    for k in range(3):
        M = A.copy()
        M[:, k] = e
        y[k] = (
            M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
            - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
            + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0])
        ) / det
    return J.T @ y


def solve_ik(
    robot: Robot,
    goal: np.ndarray,
    q0: np.ndarray,
    iterations: int = 200,
    tolerance: float = TOLERANCE,
    data: pin.Data | None = None,
) -> tuple[np.ndarray, float]:
    """``(q, error)`` from damped least squares started at ``q0``; error in m.  ``data`` is a
    reusable ``robot.model.createData()`` for callers that solve many times."""
    model, fid = robot.model, robot.ee_frame_id
    data = model.createData() if data is None else data
    lower, upper = robot.lower, robot.upper
    q = np.clip(np.asarray(q0, dtype=float), lower, upper)
    goal = np.asarray(goal, dtype=float)
    error = np.inf
    for _ in range(iterations):
        pin.framesForwardKinematics(model, data, q)
        e = goal - data.oMf[fid].translation
        error = math.sqrt(e @ e)
        if error < tolerance:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        dq = _dls_step(np.ascontiguousarray(J), e, DAMPING)
        step = np.abs(dq).max()
        if step > 0.5:  # keep steps small where the linearisation holds
            dq *= 0.5 / step
        q = np.minimum(np.maximum(q + dq, lower), upper)
    return q, error


def solve_ik_batch(
    kinematics,
    goal: np.ndarray,
    Q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 200,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`solve_ik` from every row of ``Q0`` at once: ``(Q, errors)``, errors in m.

    ``kinematics`` is a :class:`deplan.kernel.Kernel`; each row follows the same
    iteration as :func:`solve_ik` -- the damped least-squares step, at most 0.5 rad per
    joint, clipped to the limits -- compiled (:mod:`deplan.kernel.ik`), and stops once
    within ``tolerance``.
    """
    return kinematics.solve_ik(goal, Q0, lower, upper, iterations, tolerance, DAMPING)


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


SEARCH = de.DEOptions(population=60, generations=150, cr=0.9, f=0.6)


def closest_configuration(
    backend: Backend,
    goal: np.ndarray,
    rng: np.random.Generator,
    iterations: int = 40,
) -> tuple[np.ndarray, float]:
    """Return ``(q, error)``: the configuration within limits nearest ``goal``, its distance (m)."""
    robot = backend.robot
    goal = np.asarray(goal, dtype=float)
    lower, upper = robot.lower, robot.upper

    def distance(Q: np.ndarray) -> np.ndarray:
        return np.linalg.norm(backend.ee_position(Q) - goal, axis=1)

    result = de.minimize(distance, lower, upper, rng, SEARCH)
    q, err = result.x, result.fun
    step, damping = 1e-7, 1e-6
    eye = np.eye(robot.nq)
    for _ in range(iterations):
        probes = np.vstack([q, q + step * eye])
        x = backend.ee_position(probes)
        residual = x[0] - goal
        jac = (x[1:] - x[0]).T / step  # (3, nq)
        delta = -np.linalg.solve(jac.T @ jac + damping * eye, jac.T @ residual)
        candidate = np.clip(q + delta, lower, upper)
        cand_err = float(distance(candidate[None])[0])
        if cand_err >= err:
            damping *= 10.0
            if damping > 1e6:
                break
            continue
        q, err, damping = candidate, cand_err, max(damping / 10.0, 1e-12)
        if err < 1e-12:
            break
    return q, float(err)
