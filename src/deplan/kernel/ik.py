"""Position inverse kinematics for many starts at once, compiled.

For each row: ``error = |x_goal - x(q)|``; while it is at least ``tolerance`` (at most
``iterations`` times) take the damped least-squares step
``dq = J^T (J J^T + lambda^2 I)^-1 e`` (``J`` the frame's position Jacobian in world
axes; the 3x3 solve by Cramer's rule), scaled so no joint moves more than 0.5 rad,
and clip to the joint limits.  The error returned is the one last measured, as in
:func:`deplan.planning.ik.solve_ik`, which this follows step for step.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.kernel.fk import fk_one, position_jacobian

MAX_STEP = 0.5  # rad


@numba.njit(cache=True, inline="always")
def _det3(M: np.ndarray) -> float:
    return (
        M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
        - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
        + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0])
    )


@numba.njit(cache=True, nogil=True)
def ik_rows(
    kin: tuple,
    joint: int,
    offset: np.ndarray,
    goal: np.ndarray,
    Q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tolerance: float,
    damping: float,
    errors: np.ndarray,
) -> None:
    """Solve in place: each row of ``Q`` (rad) moves towards ``goal`` (m); ``errors[n]``
    (m) is its last measured distance."""
    nj, nq = kin[0].shape[0], Q.shape[1]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    x, e, y = np.empty(3), np.empty(3), np.empty(3)
    J = np.empty((3, nq))
    A, M = np.empty((3, 3)), np.empty((3, 3))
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
            if errors[n] < tolerance:
                break
            position_jacobian(kin, R, p, x, joint, J)
            for r in range(3):
                for c in range(3):
                    s = 0.0
                    for k in range(nq):
                        s += J[r, k] * J[c, k]
                    A[r, c] = s + (damping * damping if r == c else 0.0)
            det = _det3(A)
            for c in range(3):
                M[:] = A
                M[0, c], M[1, c], M[2, c] = e[0], e[1], e[2]
                y[c] = _det3(M) / det
            step = 0.0
            for k in range(nq):
                dq = J[0, k] * y[0] + J[1, k] * y[1] + J[2, k] * y[2]
                if abs(dq) > step:
                    step = abs(dq)
            scale = MAX_STEP / step if step > MAX_STEP else 1.0
            for k in range(nq):
                dq = (J[0, k] * y[0] + J[1, k] * y[1] + J[2, k] * y[2]) * scale
                q[k] = min(max(q[k] + dq, lower[k]), upper[k])
