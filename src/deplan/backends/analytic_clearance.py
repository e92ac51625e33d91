"""Compiled kernels of the analytic backend's clearances: capsules against spheres and itself.

The arm's three links are capsules on the joint-to-joint segments of the closed-form
kinematics (:mod:`deplan.backends.analytic`); the obstacles are spheres.  One kernel
measures one configuration over the active pairs, and two batch it: over samples
(:func:`min_clearance`) and along straight motions, sampled as
:mod:`deplan.collision.sweep` says (:func:`sweep_clearance`).
"""

from __future__ import annotations

import numba
import numpy as np

from deplan import geometry
from deplan.collision.sweep import next_sample


@numba.njit(cache=True)
def config_clearance(
    t1,
    t2,
    t3,
    cx,
    cy,
    cz,
    L1,
    L2,
    L3,
    seg_radius,
    sphere_radius,
    obstacle_active,
    self_active,
    floor,
):
    """Smallest clearance of one configuration over the active pairs, and ``floor``.

    Pairs: capsule c with sphere j (centre ``cx[j], cy[j], cz[j]``) where
    ``obstacle_active[c, j]``, and the column-forearm pair, the arm's only
    non-adjacent one, when ``self_active``.
    """
    s1, c1 = np.sin(t1), np.cos(t1)
    s2, c2 = np.sin(t2), np.cos(t2)
    s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
    ex, ey, ez = L2 * s1 * s2, L2 * c1 * s2, L1 + L2 * c2  # elbow
    fx, fy, fz = L3 * s1 * s23, L3 * c1 * s23, L3 * c23  # elbow -> end effector
    best = floor
    if self_active:
        d = geometry.segment_distance(
            0.0, 0.0, 0.0, 0.0, 0.0, L1, ex, ey, ez, ex + fx, ey + fy, ez + fz
        )
        best = min(best, d - seg_radius[0] - seg_radius[2])
    inv1, inv2, inv3 = 1.0 / (L1 * L1), 1.0 / (L2 * L2), 1.0 / (L3 * L3)
    for j in range(cx.shape[0]):
        x, y, z = cx[j], cy[j], cz[j]
        if obstacle_active[0, j]:
            d = geometry.segment_offset(0.0, 0.0, 0.0, 0.0, 0.0, L1, inv1, x, y, z)
            best = min(best, d - seg_radius[0] - sphere_radius[j])
        if obstacle_active[1, j]:
            d = geometry.segment_offset(0.0, 0.0, L1, ex, ey, ez - L1, inv2, x, y, z)
            best = min(best, d - seg_radius[1] - sphere_radius[j])
        if obstacle_active[2, j]:
            d = geometry.segment_offset(ex, ey, ez, fx, fy, fz, inv3, x, y, z)
            best = min(best, d - seg_radius[2] - sphere_radius[j])
    return best


@numba.njit(cache=True)
def min_clearance(Q, centers, L1, L2, L3, seg_radius, sphere_radius, check_self):
    """:func:`config_clearance` of every sample over all pairs, obstacles at ``centers[s]``."""
    S, N, J = Q.shape[0], Q.shape[1], centers.shape[1]
    out = np.empty((S, N))
    everything = np.ones((3, J), dtype=np.bool_)
    for s in range(S):
        cx, cy, cz = centers[s, :, 0].copy(), centers[s, :, 1].copy(), centers[s, :, 2].copy()
        for n in range(N):
            out[s, n] = config_clearance(
                Q[s, n, 0],
                Q[s, n, 1],
                Q[s, n, 2],
                cx,
                cy,
                cz,
                L1,
                L2,
                L3,
                seg_radius,
                sphere_radius,
                everything,
                check_self,
                np.inf,
            )
    return out


@numba.njit(cache=True)
def sweep_clearance(
    q_prev,
    Q,
    start,
    t_prev,
    dt,
    centers0,
    velocities,
    lipschitz_of,
    margin,
    grid,
    L1,
    L2,
    L3,
    seg_radius,
    sphere_radius,
    obstacle_active,
    self_active,
    floor,
):
    """Smallest sampled clearance of each straight motion from ``q_prev`` to a row of ``Q``.

    Sampled as :mod:`deplan.collision.sweep` says; obstacles move from ``centers0`` at
    ``velocities``, pairs as in :func:`config_clearance`.
    """
    N, J = Q.shape[0], centers0.shape[0]
    out = np.empty(N)
    cx, cy, cz = np.empty(J), np.empty(J), np.empty(J)
    for n in range(N):
        d1, d2, d3 = Q[n, 0] - q_prev[0], Q[n, 1] - q_prev[1], Q[n, 2] - q_prev[2]
        lipschitz = lipschitz_of[n]
        k = next_sample(0, grid, start, margin, lipschitz)
        best = np.inf
        while k <= grid:
            tau = k / grid
            t = t_prev + tau * dt
            for j in range(J):
                cx[j] = centers0[j, 0] + t * velocities[j, 0]
                cy[j] = centers0[j, 1] + t * velocities[j, 1]
                cz[j] = centers0[j, 2] + t * velocities[j, 2]
            c = config_clearance(
                q_prev[0] + tau * d1,
                q_prev[1] + tau * d2,
                q_prev[2] + tau * d3,
                cx,
                cy,
                cz,
                L1,
                L2,
                L3,
                seg_radius,
                sphere_radius,
                obstacle_active,
                self_active,
                floor,
            )
            best = min(best, c)
            k = next_sample(k, grid, c, margin, lipschitz)
        out[n] = best
    return out
