"""Inverse kinematics for many starts at once, compiled: deplan's one IK.

Damped least squares within joint limits.  For each row ``q`` of ``Q`` (rad), at most
``iterations`` times: measure the error

    e = [x_goal - x(q); w log3(R_goal R(q)^T)]        (m; rad times ``w``, m/rad)

(``x``, ``R`` the frame's world position and rotation; the orientation rows only for a
pose goal, ``rows = 6``), stop when ``|x_goal - x| < tolerance`` (and, for a pose, the
angle of ``R_goal^T R`` is below ``angle_tolerance``), else take the step

    dq = J^T (J J^T + lambda^2 I)^-1 e,    J = [J_x; w J_w]

(``J_x`` the position Jacobian in world axes, ``J_w`` column j the world axis of joint j),
scaled so no joint moves more than ``MAX_STEP``, and clip to the joint limits.  Position
IK is the 3-row case: its 3x3 solve is by Cramer's rule, the 6x6 one by Cholesky (the
matrix is symmetric positive definite).  With ``w = 0`` the 6-row case takes the 3-row
case's steps (to rounding).  Errors and angles returned are the ones last measured.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from deplan.kernel.fk import fk_one, position_jacobian

MAX_STEP = 0.5  # rad


@numba.njit(cache=True, inline="always")
def det3(M: np.ndarray) -> float:
    """The determinant of a 3x3 matrix (cofactors along the first row)."""
    return (
        M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
        - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
        + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0])
    )


@numba.njit(cache=True, inline="always")
def _cramer3(A: np.ndarray, e: np.ndarray, M: np.ndarray, y: np.ndarray) -> None:
    """``y = A^-1 e`` for 3x3 ``A`` by Cramer's rule (``M`` scratch)."""
    det = det3(A)
    for c in range(3):
        M[:] = A
        M[0, c], M[1, c], M[2, c] = e[0], e[1], e[2]
        y[c] = det3(M) / det


@numba.njit(cache=True, inline="always")
def _cholesky_solve(A: np.ndarray, e: np.ndarray, n: int, y: np.ndarray) -> None:
    """``y = A^-1 e`` for symmetric positive definite ``A`` (n x n), factored in place."""
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        A[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / A[j, j]
    for i in range(n):  # L z = e
        s = e[i]
        for k in range(i):
            s -= A[i, k] * y[k]
        y[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):  # L^T y = z
        s = y[i]
        for k in range(i + 1, n):
            s -= A[k, i] * y[k]
        y[i] = s / A[i, i]


@numba.njit(cache=True, inline="always")
def rotation_angle(trace: float) -> float:
    """The angle (rad) of a rotation of trace ``trace``: ``arccos((tr - 1) / 2)``."""
    return math.acos(min(1.0, max(-1.0, (trace - 1.0) / 2.0)))


@numba.njit(cache=True)
def log3(M: np.ndarray, out: np.ndarray) -> None:
    """``out``: the rotation vector (rad, axis times angle) of the rotation ``M`` (3x3);
    within 1e-3 rad of pi the axis comes from the symmetric part
    ``(M + M^T) / 2 = c I + (1 - c) a a^T`` (``c = cos(angle)``), its sign from ``vee(M)``."""
    angle = rotation_angle(M[0, 0] + M[1, 1] + M[2, 2])
    vx, vy, vz = M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]
    if angle <= math.pi - 1e-3:
        f = 0.5 if angle < 1e-8 else angle / (2.0 * math.sin(max(angle, 1e-8)))
        out[0], out[1], out[2] = f * vx, f * vy, f * vz
        return
    # near pi arccos loses half the digits: the angle from atan2(sin, cos), sin = |vee| / 2
    c = min(1.0, max(-1.0, (M[0, 0] + M[1, 1] + M[2, 2] - 1.0) / 2.0))
    angle = math.atan2(0.5 * math.sqrt(vx * vx + vy * vy + vz * vz), c)
    i = 0
    for k in range(1, 3):
        if M[k, k] > M[i, i]:
            i = k
    ai = math.sqrt(max(0.0, (M[i, i] - c) / (1.0 - c)))
    for k in range(3):
        out[k] = ai if k == i else 0.5 * (M[i, k] + M[k, i]) / ((1.0 - c) * ai)
    if out[0] * vx + out[1] * vy + out[2] * vz < 0.0:  # vee = 2 sin(angle) a
        angle = -angle
    for k in range(3):
        out[k] *= angle


@numba.njit(cache=True, inline="always")
def _ee_rotation(R: np.ndarray, joint: int, frame_rotation: np.ndarray, rotation, Ree) -> float:
    """``Ree = R_joint frame_rotation`` (the frame's world rotation); returns the angle
    (rad) of ``rotation^T Ree``."""
    trace = 0.0
    for r in range(3):
        for c in range(3):
            Ree[r, c] = (
                R[joint, r, 0] * frame_rotation[0, c]
                + R[joint, r, 1] * frame_rotation[1, c]
                + R[joint, r, 2] * frame_rotation[2, c]
            )
            trace += rotation[r, c] * Ree[r, c]
    return rotation_angle(trace)


@numba.njit(cache=True, inline="always")
def _orientation_rows(kin, R, joint, rotation, Ree, weight, D, w, e, J) -> None:
    """Rows 3-5 of ``e`` and ``J``: ``weight log3(rotation Ree^T)`` and ``weight`` times the
    world axes of the joints from ``joint`` to the base (``D``, ``w`` scratch)."""
    parents, axis, idx_q = kin[0], kin[3], kin[4]
    for r in range(3):  # D = R_goal R_ee^T
        for c in range(3):
            D[r, c] = rotation[r, 0] * Ree[c, 0] + rotation[r, 1] * Ree[c, 1]
            D[r, c] += rotation[r, 2] * Ree[c, 2]
    log3(D, w)
    for r in range(3):
        e[3 + r] = weight * w[r]
    J[3:] = 0.0
    j = joint
    while j > 0:
        a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
        for r in range(3):
            J[3 + r, idx_q[j]] = weight * (R[j, r, 0] * a0 + R[j, r, 1] * a1 + R[j, r, 2] * a2)
        j = parents[j]


@numba.njit(cache=True, inline="always")
def _column_dot(J: np.ndarray, y: np.ndarray, rows: int, k: int) -> float:
    """``(J^T y)[k]`` over the first ``rows`` rows, summed in row order."""
    dq = J[0, k] * y[0] + J[1, k] * y[1] + J[2, k] * y[2]
    for r in range(3, rows):
        dq += J[r, k] * y[r]
    return dq


@numba.njit(cache=True, inline="always")
def _step(J, e, rows: int, damping: float, A, M, y, q, lower, upper) -> None:
    """``q += dq``, ``dq = J^T (J J^T + damping^2 I)^-1 e`` over the first ``rows`` rows,
    scaled to at most ``MAX_STEP`` per joint, clipped to ``[lower, upper]``."""
    nq = J.shape[1]
    for r in range(rows):
        for c in range(rows):
            s = 0.0
            for k in range(nq):
                s += J[r, k] * J[c, k]
            A[r, c] = s + (damping * damping if r == c else 0.0)
    if rows == 3:
        _cramer3(A[:3, :3], e, M, y)
    else:
        _cholesky_solve(A, e, 6, y)
    step = 0.0
    for k in range(nq):
        size = abs(_column_dot(J, y, rows, k))
        if size > step:
            step = size
    scale = MAX_STEP / step if step > MAX_STEP else 1.0
    for k in range(nq):
        dq = _column_dot(J, y, rows, k) * scale
        q[k] = min(max(q[k] + dq, lower[k]), upper[k])


@numba.njit(cache=True, nogil=True)
def dls_rows(
    kin: tuple,
    joint: int,
    offset: np.ndarray,
    frame_rotation: np.ndarray,
    goal: np.ndarray,
    rotation: np.ndarray,
    rows: int,
    weight: float,
    Q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tolerance: float,
    angle_tolerance: float,
    damping: float,
    errors: np.ndarray,
    angles: np.ndarray,
) -> None:
    """Solve in place (module docstring): each row of ``Q`` (rad) moves towards ``goal``
    (m) and, for ``rows = 6``, ``rotation`` (3x3, world) with orientation weight ``weight``
    (m/rad); the frame sits at ``offset`` (m), rotated by ``frame_rotation``, on ``joint``.
    ``errors[n]`` (m) and ``angles[n]`` (rad, for ``rows = 6``) as last measured."""
    nj, nq = kin[0].shape[0], Q.shape[1]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    x, e, y = np.empty(3), np.empty(6), np.empty(6)
    J = np.zeros((6, nq))
    A, M = np.empty((6, 6)), np.empty((3, 3))
    Ree, D, w = np.empty((3, 3)), np.empty((3, 3)), np.empty(3)
    for n in range(Q.shape[0]):
        q = Q[n]
        for _ in range(iterations):
            fk_one(kin, q, joint, R, p, L, E)
            err2 = 0.0
            for r in range(3):
                x[r] = p[joint, r] + R[joint, r, 0] * offset[0] + R[joint, r, 1] * offset[1]
                x[r] += R[joint, r, 2] * offset[2]
                e[r] = goal[r] - x[r]
                err2 += e[r] * e[r]
            errors[n] = np.sqrt(err2)
            if rows == 6:
                angles[n] = _ee_rotation(R, joint, frame_rotation, rotation, Ree)
                if errors[n] < tolerance and angles[n] < angle_tolerance:
                    break
            elif errors[n] < tolerance:
                break
            position_jacobian(kin, R, p, x, joint, J[:3])
            if rows == 6:
                _orientation_rows(kin, R, joint, rotation, Ree, weight, D, w, e, J)
            _step(J, e, rows, damping, A, M, y, q, lower, upper)
