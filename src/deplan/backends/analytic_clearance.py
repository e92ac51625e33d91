"""Compiled kernels of the analytic backend's clearances: capsules against spheres, planes
and itself.

The arm's three links are capsules on the joint-to-joint segments of the closed-form
kinematics (:mod:`deplan.backends.analytic`).  The obstacles are spheres (centre ``x``,
radius ``R``: ``d(x, AB) - r - R``, :func:`config_clearance`) and planes (a point ``x``
on it, outward unit normal ``n``, the solid ``n . (p - x) <= 0``:
``min(n . (A - x), n . (B - x)) - r``, exact in penetration too, :func:`plane_clearance`;
a floor pair checked by one end of the link takes that end's height alone).  Each
measures one configuration over its active pairs; two kernels batch them: over samples
(:func:`min_clearance`) and along straight motions, sampled as
:mod:`deplan.backends.sweep` says (:func:`sweep_clearance`).  Without planes the sphere
kernel runs alone, as it did before planes.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan import geometry
from deplan.backends.sweep import next_sample


@numba.njit(cache=True, inline="always")
def _height(nx, ny, nz, px, py, pz, x, y, z):
    """``n . (p - x)`` (m): the signed height of ``p`` over the plane through ``x``."""
    return nx * (px - x) + ny * (py - y) + nz * (pz - z)


@numba.njit(cache=True, inline="always")
def _lower(ha, hb, end):
    """The link's lowest height over the plane: both ends (``end`` 0), or only end A (1)
    or end B (2) (:mod:`deplan.kernel.obstacles`)."""
    if end == 0:
        return min(ha, hb)
    return ha if end == 1 else hb


@numba.njit(cache=True)
def plane_clearance(t1, t2, t3, cx, cy, cz, L1, L2, L3, seg_radius, normals, ends, active, best):
    """``min(best, clearance of each active link-plane pair)`` (m) of one configuration:
    plane j through ``(cx[j], cy[j], cz[j])`` with unit normal ``normals[j]``, link c met by
    its ends ``ends[c, j]``, where ``active[c, j]``.  The links' ends are the base (origin),
    the shoulder ``(0, 0, L1)``, the elbow and the end effector."""
    s1, c1 = np.sin(t1), np.cos(t1)
    s2, c2 = np.sin(t2), np.cos(t2)
    s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
    ex, ey, ez = L2 * s1 * s2, L2 * c1 * s2, L1 + L2 * c2  # elbow
    wx, wy, wz = ex + L3 * s1 * s23, ey + L3 * c1 * s23, ez + L3 * c23  # end effector
    for j in range(cx.shape[0]):
        if not (active[0, j] or active[1, j] or active[2, j]):
            continue
        x, y, z = cx[j], cy[j], cz[j]
        nx, ny, nz = normals[j, 0], normals[j, 1], normals[j, 2]
        h0 = _height(nx, ny, nz, 0.0, 0.0, 0.0, x, y, z)
        h1 = _height(nx, ny, nz, 0.0, 0.0, L1, x, y, z)
        h2 = _height(nx, ny, nz, ex, ey, ez, x, y, z)
        h3 = _height(nx, ny, nz, wx, wy, wz, x, y, z)
        if active[0, j]:
            best = min(best, _lower(h0, h1, ends[0, j]) - seg_radius[0])
        if active[1, j]:
            best = min(best, _lower(h1, h2, ends[1, j]) - seg_radius[1])
        if active[2, j]:
            best = min(best, _lower(h2, h3, ends[2, j]) - seg_radius[2])
    return best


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
def min_clearance(
    Q, centers, L1, L2, L3, seg_radius, sphere_radius, spheres, check_self, planes, normals, ends
):
    """The clearance of every sample over its pairs (m), obstacles at ``centers[s]``:
    :func:`config_clearance` over the sphere pairs ``spheres (3, J)`` (and the self pair
    when ``check_self``), then :func:`plane_clearance` over the plane pairs ``planes (3,
    J)`` when there is one."""
    S, N = Q.shape[0], Q.shape[1]
    out = np.empty((S, N))
    with_planes = planes.any()
    for s in range(S):
        cx, cy, cz = centers[s, :, 0].copy(), centers[s, :, 1].copy(), centers[s, :, 2].copy()
        for n in range(N):
            t1, t2, t3 = Q[s, n, 0], Q[s, n, 1], Q[s, n, 2]
            c = config_clearance(
                t1, t2, t3, cx, cy, cz, L1, L2, L3, seg_radius, sphere_radius, spheres,
                check_self, np.inf,
            )  # fmt: skip
            if with_planes:
                c = plane_clearance(
                    t1, t2, t3, cx, cy, cz, L1, L2, L3, seg_radius, normals, ends, planes, c
                )
            out[s, n] = c
    return out


@numba.njit(cache=True)
def sweep_clearance(
    q_prev,
    Q,
    start,
    centers,
    lipschitz_of,
    margin,
    grid,
    arm,
    sphere_radius,
    spheres,
    self_active,
    planes,
    normals,
    ends,
    floor,
):
    """Smallest sampled clearance of each straight motion from ``q_prev`` to a row of ``Q``.

    Sampled as :mod:`deplan.backends.sweep` says; the obstacles are at ``centers[k - 1]``
    (``(grid, J, 3)``) at grid index k; ``arm = (L1, L2, L3, seg_radius)``; pairs as in
    :func:`min_clearance`, ``spheres`` and ``planes`` the active ones, the result at most
    ``floor``.
    """
    L1, L2, L3, seg_radius = arm
    N, J = Q.shape[0], centers.shape[1]
    out = np.empty(N)
    cx, cy, cz = np.empty(J), np.empty(J), np.empty(J)
    with_planes = planes.any()
    for n in range(N):
        d1, d2, d3 = Q[n, 0] - q_prev[0], Q[n, 1] - q_prev[1], Q[n, 2] - q_prev[2]
        lipschitz = lipschitz_of[n]
        k = next_sample(0, grid, start, margin, lipschitz)
        best = np.inf
        while k <= grid:
            tau = k / grid
            for j in range(J):
                cx[j] = centers[k - 1, j, 0]
                cy[j] = centers[k - 1, j, 1]
                cz[j] = centers[k - 1, j, 2]
            t1, t2, t3 = q_prev[0] + tau * d1, q_prev[1] + tau * d2, q_prev[2] + tau * d3
            c = config_clearance(
                t1, t2, t3, cx, cy, cz, L1, L2, L3, seg_radius, sphere_radius, spheres,
                self_active, floor,
            )  # fmt: skip
            if with_planes:
                c = plane_clearance(
                    t1, t2, t3, cx, cy, cz, L1, L2, L3, seg_radius, normals, ends, planes, c
                )
            best = min(best, c)
            k = next_sample(k, grid, c, margin, lipschitz)
        out[n] = best
    return out
