"""Compiled rigid-body dynamics: kinetic and potential energy, and inverse dynamics (RNEA).

Energies (J), from world-frame body quantities (placements as in :mod:`deplan.kernel.fk`):

    U = -sum_j m_j g . (p_j + R_j c_j)                     (= sum_j m_j |g| z_j for g = -|g| e_z)
    T = sum_j 1/2 m_j |v_j|^2 + 1/2 w_j^T (R_j I_j R_j^T) w_j
    w_j = w_par + qd_j R_j a_j,   o_j = o_par + w_par x (p_j - p_par),   v_j = o_j + w_j x R_j c_j

(``w`` angular velocity, rad/s; ``o`` the velocity of joint j's origin, which lies on its
axis; ``v`` that of the centre of mass, m/s).  ``T = 1/2 qd^T M(q) qd`` and ``U`` equal
Pinocchio's ``computeKineticEnergy`` / ``computePotentialEnergy``.

Inverse dynamics ``tau = M(q) qdd + C(q, qd) qd + g(q)`` (N m) is the recursive
Newton-Euler algorithm in body frames (Featherstone; Pinocchio's ``rnea``), spatial motion
``(linear, angular)`` and force ``(force, torque)``, ``S_j = (0, a_j)``:

    forward:   v_j = X_j^-1 v_par + S_j qd_j,   a_j = X_j^-1 a_par + S_j qdd_j + v_j x S_j qd_j,
               a_0 = -g,   f_j = I_j a_j + v_j x* (I_j v_j)
    backward:  tau_j = S_j . f_j,   f_par += X_j f_j

with ``X_j = (Rl_j, Xt_j)`` joint j's placement in its parent: ``X^-1 m = (Rl^T (l - t x w),
Rl^T w)``, ``X f = (Rl f, Rl n + t x Rl f)``, and ``I (l, w) = (m (l - c x w), I_c w + c x f)``.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.kernel.fk import fk_one, local_rotation


@numba.njit(cache=True, inline="always")
def _body_kinetic(
    j: int,
    par: int,
    qd: float,
    axis: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    rc: np.ndarray,
    mass: float,
    inertia: np.ndarray,
    w: np.ndarray,
    o: np.ndarray,
) -> float:
    """Body j's kinetic energy (J); updates its ``w[j]`` and ``o[j]`` from its parent's."""
    for r in range(3):
        w[j, r] = w[par, r] + qd * (
            R[j, r, 0] * axis[0] + R[j, r, 1] * axis[1] + R[j, r, 2] * axis[2]
        )
    dx, dy, dz = p[j, 0] - p[par, 0], p[j, 1] - p[par, 1], p[j, 2] - p[par, 2]
    o[j, 0] = o[par, 0] + w[par, 1] * dz - w[par, 2] * dy
    o[j, 1] = o[par, 1] + w[par, 2] * dx - w[par, 0] * dz
    o[j, 2] = o[par, 2] + w[par, 0] * dy - w[par, 1] * dx
    vx = o[j, 0] + w[j, 1] * rc[2] - w[j, 2] * rc[1]
    vy = o[j, 1] + w[j, 2] * rc[0] - w[j, 0] * rc[2]
    vz = o[j, 2] + w[j, 0] * rc[1] - w[j, 1] * rc[0]
    # w^T R I R^T w = (R^T w)^T I (R^T w)
    bx = R[j, 0, 0] * w[j, 0] + R[j, 1, 0] * w[j, 1] + R[j, 2, 0] * w[j, 2]
    by = R[j, 0, 1] * w[j, 0] + R[j, 1, 1] * w[j, 1] + R[j, 2, 1] * w[j, 2]
    bz = R[j, 0, 2] * w[j, 0] + R[j, 1, 2] * w[j, 1] + R[j, 2, 2] * w[j, 2]
    I = inertia  # noqa: E741
    rot = (
        bx * (I[0, 0] * bx + I[0, 1] * by + I[0, 2] * bz)
        + by * (I[1, 0] * bx + I[1, 1] * by + I[1, 2] * bz)
        + bz * (I[2, 0] * bx + I[2, 1] * by + I[2, 2] * bz)
    )
    return 0.5 * (mass * (vx * vx + vy * vy + vz * vz) + rot)


@numba.njit(cache=True, nogil=True)
def energy_rows(
    lo: int,
    hi: int,
    kin: tuple,
    dyn: tuple,
    Q: np.ndarray,  # fmt: skip
    V: np.ndarray,
    kinetic: np.ndarray,
    potential: np.ndarray,
    want_kinetic: bool,
) -> None:
    """``kinetic[n] = T(Q[n], V[n])`` (when ``want_kinetic``) and ``potential[n] = U(Q[n])`` (J)."""
    parents, axis, idx_q = kin[0], kin[3], kin[4]
    mass, lever, inertia, gravity = dyn
    nj = parents.shape[0]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    w, o = np.zeros((nj, 3)), np.zeros((nj, 3))
    rc = np.empty(3)
    for n in range(lo, hi):
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        T, U = 0.0, 0.0
        for j in range(1, nj):
            for r in range(3):
                rc[r] = R[j, r, 0] * lever[j, 0] + R[j, r, 1] * lever[j, 1]
                rc[r] += R[j, r, 2] * lever[j, 2]
            for r in range(3):
                U -= mass[j] * gravity[r] * (p[j, r] + rc[r])
            if want_kinetic:
                qd = V[n, idx_q[j]]
                T += _body_kinetic(j, parents[j], qd, axis[j], R, p, rc, mass[j], inertia[j], w, o)
        if want_kinetic:
            kinetic[n] = T
        potential[n] = U


@numba.njit(cache=True, inline="always")
def _motion_inv(R: np.ndarray, t: np.ndarray, m: np.ndarray, src: int, dst: int) -> None:
    """``m[dst] = X^-1 m[src]`` for ``X = (R, t)``: ``(R^T (l - t x w), R^T w)``."""
    wx, wy, wz = m[src, 3], m[src, 4], m[src, 5]
    lx = m[src, 0] - (t[1] * wz - t[2] * wy)
    ly = m[src, 1] - (t[2] * wx - t[0] * wz)
    lz = m[src, 2] - (t[0] * wy - t[1] * wx)
    for k in range(3):
        m[dst, k] = R[0, k] * lx + R[1, k] * ly + R[2, k] * lz
        m[dst, 3 + k] = R[0, k] * wx + R[1, k] * wy + R[2, k] * wz


@numba.njit(cache=True, inline="always")
def _inertia_apply(m: float, c: np.ndarray, Ic: np.ndarray, x: np.ndarray) -> tuple:
    """Spatial inertia times motion ``x = (l, w)``: ``(m (l - c x w), Ic w + c x f)``."""
    w0, w1, w2 = x[3], x[4], x[5]
    f0 = m * (x[0] - (c[1] * w2 - c[2] * w1))
    f1 = m * (x[1] - (c[2] * w0 - c[0] * w2))
    f2 = m * (x[2] - (c[0] * w1 - c[1] * w0))
    n0 = Ic[0, 0] * w0 + Ic[0, 1] * w1 + Ic[0, 2] * w2 + c[1] * f2 - c[2] * f1
    n1 = Ic[1, 0] * w0 + Ic[1, 1] * w1 + Ic[1, 2] * w2 + c[2] * f0 - c[0] * f2
    n2 = Ic[2, 0] * w0 + Ic[2, 1] * w1 + Ic[2, 2] * w2 + c[0] * f1 - c[1] * f0
    return f0, f1, f2, n0, n1, n2


@numba.njit(cache=True, inline="always")
def _forward_body(
    kin: tuple,
    dyn: tuple,
    j: int,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    Rl: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    f: np.ndarray,
    E: np.ndarray,
) -> None:
    """The forward pass for body j: ``Rl[j]``, ``v[j]``, ``a[j]`` and ``f[j]``."""
    parents, jtrans, axis, idx_q = kin[0], kin[2], kin[3], kin[4]
    mass, lever, inertia = dyn[0], dyn[1], dyn[2]
    par, iq = parents[j], idx_q[j]
    local_rotation(kin, j, q, Rl[j], E)
    _motion_inv(Rl[j], jtrans[j], v, par, j)
    _motion_inv(Rl[j], jtrans[j], a, par, j)
    ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
    # a += v x (S qd): S qd = (0, s), v x (0, s) = (l x s, w x s)
    sx, sy, sz = ax * qd[iq], ay * qd[iq], az * qd[iq]
    l0, l1, l2, w0, w1, w2 = v[j, 0], v[j, 1], v[j, 2], v[j, 3], v[j, 4], v[j, 5]
    a[j, 0] += l1 * sz - l2 * sy
    a[j, 1] += l2 * sx - l0 * sz
    a[j, 2] += l0 * sy - l1 * sx
    a[j, 3] += w1 * sz - w2 * sy + ax * qdd[iq]
    a[j, 4] += w2 * sx - w0 * sz + ay * qdd[iq]
    a[j, 5] += w0 * sy - w1 * sx + az * qdd[iq]
    v[j, 3] += sx
    v[j, 4] += sy
    v[j, 5] += sz
    # f = I a + v x* (I v),  v x* h = (w x h_l, w x h_a + l x h_l)
    f[j, 0], f[j, 1], f[j, 2], f[j, 3], f[j, 4], f[j, 5] = _inertia_apply(
        mass[j], lever[j], inertia[j], a[j]
    )
    hl0, hl1, hl2, ha0, ha1, ha2 = _inertia_apply(mass[j], lever[j], inertia[j], v[j])
    l0, l1, l2, w0, w1, w2 = v[j, 0], v[j, 1], v[j, 2], v[j, 3], v[j, 4], v[j, 5]
    f[j, 0] += w1 * hl2 - w2 * hl1
    f[j, 1] += w2 * hl0 - w0 * hl2
    f[j, 2] += w0 * hl1 - w1 * hl0
    f[j, 3] += w1 * ha2 - w2 * ha1 + l1 * hl2 - l2 * hl1
    f[j, 4] += w2 * ha0 - w0 * ha2 + l2 * hl0 - l0 * hl2
    f[j, 5] += w0 * ha1 - w1 * ha0 + l0 * hl1 - l1 * hl0


@numba.njit(cache=True, inline="always")
def _backward_body(kin: tuple, j: int, Rl: np.ndarray, f: np.ndarray, tau: np.ndarray) -> None:
    """The backward pass for body j: ``tau_j = S_j . f_j``, ``f_par += X_j f_j``."""
    parents, jtrans, axis, idx_q = kin[0], kin[2], kin[3], kin[4]
    tau[idx_q[j]] = axis[j, 0] * f[j, 3] + axis[j, 1] * f[j, 4] + axis[j, 2] * f[j, 5]
    par = parents[j]
    if par == 0:
        return
    R, t = Rl[j], jtrans[j]
    fx = R[0, 0] * f[j, 0] + R[0, 1] * f[j, 1] + R[0, 2] * f[j, 2]
    fy = R[1, 0] * f[j, 0] + R[1, 1] * f[j, 1] + R[1, 2] * f[j, 2]
    fz = R[2, 0] * f[j, 0] + R[2, 1] * f[j, 1] + R[2, 2] * f[j, 2]
    nx = R[0, 0] * f[j, 3] + R[0, 1] * f[j, 4] + R[0, 2] * f[j, 5]
    ny = R[1, 0] * f[j, 3] + R[1, 1] * f[j, 4] + R[1, 2] * f[j, 5]
    nz = R[2, 0] * f[j, 3] + R[2, 1] * f[j, 4] + R[2, 2] * f[j, 5]
    f[par, 0] += fx
    f[par, 1] += fy
    f[par, 2] += fz
    f[par, 3] += nx + t[1] * fz - t[2] * fy
    f[par, 4] += ny + t[2] * fx - t[0] * fz
    f[par, 5] += nz + t[0] * fy - t[1] * fx


@numba.njit(cache=True, nogil=True)
def rnea_rows(
    lo: int,
    hi: int,
    kin: tuple,
    dyn: tuple,
    Q: np.ndarray,
    V: np.ndarray,
    Acc: np.ndarray,
    tau: np.ndarray,
) -> None:
    """``tau[n] = rnea(Q[n], V[n], Acc[n])`` (N m) for rows ``lo..hi``."""
    gravity = dyn[3]
    nj = kin[0].shape[0]
    Rl = np.empty((nj, 3, 3))
    v, a, f = np.zeros((nj, 6)), np.zeros((nj, 6)), np.zeros((nj, 6))
    E = np.empty((3, 3))
    for r in range(3):
        a[0, r] = -gravity[r]
    for n in range(lo, hi):
        for j in range(1, nj):
            _forward_body(kin, dyn, j, Q[n], V[n], Acc[n], Rl, v, a, f, E)
        for j in range(nj - 1, 0, -1):
            _backward_body(kin, j, Rl, f, tau[n])
