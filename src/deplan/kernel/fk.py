"""Compiled forward kinematics: joint placements, frame positions, capsule segments, and
the end effector's position Jacobian.

For one configuration ``q`` (rad), with ``E_j = exp(q_j [a_j]x) = c I + s [a_j]x +
(1 - c) a_j a_j^T`` (Rodrigues, unit axis ``a_j``, ``c = cos q_j``, ``s = sin q_j``):

    R_j = R_par (Xr_j E_j),    p_j = p_par + R_par Xt_j          (world placement of joint j)
    x_f = p_i + R_i t_f                                          (frame f on joint i, m)
    A_c = p_j + R_j a_c,  B_c = p_j + R_j b_c                    (capsule c on joint j, m)
    J[:, idx_q(j)] = (R_j a_j) x (x_ee - p_j)                    (j on the chain to the ee)

The Jacobian is ``d x_ee / d q`` (m/rad) in world axes: Pinocchio's
``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)[:3]``; columns of joints that do not move
the end effector are 0.

Each operation is a ``*_rows(lo, hi, ...)`` kernel (serial over rows ``lo..hi``, compiled
with ``nogil=True`` and cached on disk); with threads, :func:`deplan.kernel.tree.run_chunks`
runs it on chunks of rows from a pool of Python threads, so one compiled kernel serves
both ways.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def joint_rotation(ax: float, ay: float, az: float, q: float, E: np.ndarray) -> None:
    """``E = exp(q [a]x) = c I + s [a]x + (1 - c) a a^T`` (Rodrigues, unit axis a)."""
    c, s = np.cos(q), np.sin(q)
    t = 1.0 - c
    E[0, 0] = c + t * ax * ax
    E[0, 1] = t * ax * ay - s * az
    E[0, 2] = t * ax * az + s * ay
    E[1, 0] = t * ax * ay + s * az
    E[1, 1] = c + t * ay * ay
    E[1, 2] = t * ay * az - s * ax
    E[2, 0] = t * ax * az - s * ay
    E[2, 1] = t * ay * az + s * ax
    E[2, 2] = c + t * az * az


@numba.njit(cache=True, inline="always")
def local_rotation(kin: tuple, j: int, q: np.ndarray, R: np.ndarray, E: np.ndarray) -> None:
    """``R = Xr_j E_j(q)``: the rotation of joint j in its parent's frame (``E`` is scratch)."""
    jrot, axis, idx_q = kin[1], kin[3], kin[4]
    joint_rotation(axis[j, 0], axis[j, 1], axis[j, 2], q[idx_q[j]], E)
    for r in range(3):
        m0, m1, m2 = jrot[j, r, 0], jrot[j, r, 1], jrot[j, r, 2]
        for k in range(3):
            R[r, k] = m0 * E[0, k] + m1 * E[1, k] + m2 * E[2, k]


@numba.njit(cache=True, inline="always")
def fk_one(
    kin: tuple,
    q: np.ndarray,
    upto: int,
    R: np.ndarray,
    p: np.ndarray,
    L: np.ndarray,
    E: np.ndarray,
) -> None:
    """World placements ``R[j] (3, 3)``, ``p[j] (3,)`` of joints ``0..upto``; ``L``, ``E``
    are 3x3 scratch.  Joints above ``upto`` are left untouched (parents come first)."""
    parents, jtrans = kin[0], kin[2]
    for r in range(3):
        p[0, r] = 0.0
        for k in range(3):
            R[0, r, k] = 1.0 if r == k else 0.0
    for j in range(1, upto + 1):
        par = parents[j]
        local_rotation(kin, j, q, L, E)
        for r in range(3):
            a0, a1, a2 = R[par, r, 0], R[par, r, 1], R[par, r, 2]
            for k in range(3):
                R[j, r, k] = a0 * L[0, k] + a1 * L[1, k] + a2 * L[2, k]
            p[j, r] = p[par, r] + a0 * jtrans[j, 0] + a1 * jtrans[j, 1] + a2 * jtrans[j, 2]


@numba.njit(cache=True, inline="always")
def segments_one(R: np.ndarray, p: np.ndarray, caps: tuple, A: np.ndarray, B: np.ndarray) -> None:
    """World capsule ends ``A[c] = p_j + R_j a_c``, ``B[c] = p_j + R_j b_c``, j = cap_joint[c]."""
    cap_joint, cap_a, cap_b = caps[0], caps[1], caps[2]
    for c in range(cap_joint.shape[0]):
        j = cap_joint[c]
        for r in range(3):
            r0, r1, r2 = R[j, r, 0], R[j, r, 1], R[j, r, 2]
            A[c, r] = p[j, r] + r0 * cap_a[c, 0] + r1 * cap_a[c, 1] + r2 * cap_a[c, 2]
            B[c, r] = p[j, r] + r0 * cap_b[c, 0] + r1 * cap_b[c, 1] + r2 * cap_b[c, 2]


@numba.njit(cache=True, nogil=True)
def placements_rows(
    lo: int, hi: int, kin: tuple, Q: np.ndarray, R: np.ndarray, p: np.ndarray
) -> None:
    """``R[n], p[n]``: every joint's world placement for rows ``lo..hi`` of ``Q``."""
    L, E = np.empty((3, 3)), np.empty((3, 3))
    upto = kin[0].shape[0] - 1
    for n in range(lo, hi):
        fk_one(kin, Q[n], upto, R[n], p[n], L, E)


@numba.njit(cache=True, nogil=True)
def frame_rows(
    lo: int, hi: int, kin: tuple, Q: np.ndarray, joint: int, offset: np.ndarray, out: np.ndarray
) -> None:
    """``out[n] = p_joint + R_joint offset``: a frame's world position (m)."""
    nj = kin[0].shape[0]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    for n in range(lo, hi):
        fk_one(kin, Q[n], joint, R, p, L, E)
        for r in range(3):
            out[n, r] = (
                p[joint, r]
                + R[joint, r, 0] * offset[0]
                + R[joint, r, 1] * offset[1]
                + R[joint, r, 2] * offset[2]
            )


@numba.njit(cache=True, inline="always")
def position_jacobian(
    kin: tuple, R: np.ndarray, p: np.ndarray, x: np.ndarray, joint: int, out: np.ndarray
) -> None:
    """``out (3, nq)``: ``d x / d q`` of the point ``x`` (m, world) carried by ``joint``, from
    the joint placements ``R``, ``p``; column ``idx_q(j)`` of each joint j from ``joint`` to
    the base is ``(R_j a_j) x (x - p_j)``, the others 0 (m/rad)."""
    parents, axis, idx_q = kin[0], kin[3], kin[4]
    out[:] = 0.0
    j = joint
    while j > 0:
        a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
        wx = R[j, 0, 0] * a0 + R[j, 0, 1] * a1 + R[j, 0, 2] * a2
        wy = R[j, 1, 0] * a0 + R[j, 1, 1] * a1 + R[j, 1, 2] * a2
        wz = R[j, 2, 0] * a0 + R[j, 2, 1] * a1 + R[j, 2, 2] * a2
        dx, dy, dz = x[0] - p[j, 0], x[1] - p[j, 1], x[2] - p[j, 2]
        k = idx_q[j]
        out[0, k] = wy * dz - wz * dy
        out[1, k] = wz * dx - wx * dz
        out[2, k] = wx * dy - wy * dx
        j = parents[j]


@numba.njit(cache=True, nogil=True)
def jacobian_rows(
    lo: int, hi: int, kin: tuple, Q: np.ndarray, joint: int, offset: np.ndarray, out: np.ndarray
) -> None:
    """``out[n] (3, nq)``: ``d x / d q`` of the frame at ``offset`` on ``joint`` (m/rad).

    (:func:`position_jacobian` at the frame's world position.)
    """
    nj = kin[0].shape[0]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    x = np.empty(3)
    for n in range(lo, hi):
        fk_one(kin, Q[n], joint, R, p, L, E)
        for r in range(3):
            x[r] = p[joint, r] + R[joint, r, 0] * offset[0] + R[joint, r, 1] * offset[1]
            x[r] += R[joint, r, 2] * offset[2]
        position_jacobian(kin, R, p, x, joint, out[n])


@numba.njit(cache=True, nogil=True)
def segments_rows(
    lo: int, hi: int, kin: tuple, caps: tuple, Q: np.ndarray, A: np.ndarray, B: np.ndarray
) -> None:
    """``A[n], B[n] (C, 3)``: world capsule ends for rows ``lo..hi`` (m)."""
    nj = kin[0].shape[0]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    for n in range(lo, hi):
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A[n], B[n])
