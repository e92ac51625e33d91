"""Batched distances between the arm's segments and spherical obstacles.

Arrays are laid out ``(S, N, C, 3)`` for segment ends (S time samples, N
candidates, C segments) and ``(S, J, 3)`` for sphere centres (J spheres at the
time of each sample).  The kernels are compiled with numba: they are the hot
path of the analytic backend and of the paper's obstacle models.
"""

from __future__ import annotations

import numba
import numpy as np

#: Relative tolerance of the paper's test ``L1 + L2 == L`` (foot of perpendicular on segment).
FOOT_TOLERANCE = 1e-9


@numba.njit(cache=True)
def segment_offset(ax, ay, az, abx, aby, abz, inv_ab2, cx, cy, cz):
    """Distance from point C to segment ``A + u AB``, u in [0, 1], given ``1 / |AB|^2`` (m)."""
    acx, acy, acz = cx - ax, cy - ay, cz - az
    u = (acx * abx + acy * aby + acz * abz) * inv_ab2
    if u < 0.0:
        u = 0.0
    elif u > 1.0:
        u = 1.0
    dx, dy, dz = acx - u * abx, acy - u * aby, acz - u * abz
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True)
def closest_offset(ax, ay, az, bx, by, bz, cx, cy, cz):
    """Distance from point C to segment AB (m), exact, for a degenerate AB (a point) too."""
    abx, aby, abz = bx - ax, by - ay, bz - az
    ab2 = abx * abx + aby * aby + abz * abz
    inv_ab2 = 1.0 / ab2 if ab2 > 0.0 else 0.0
    return segment_offset(ax, ay, az, abx, aby, abz, inv_ab2, cx, cy, cz)


@numba.njit(cache=True)
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


#: Segments shorter than ``sqrt(POINT_EPS2)`` (m) are points; segments whose ``sin^2`` of
#: their angle is below ``PARALLEL_EPS`` are parallel.
POINT_EPS2 = 1e-30
PARALLEL_EPS = 1e-20


@numba.njit(cache=True, inline="always")
def segment_distance(px, py, pz, qx, qy, qz, rx, ry, rz, sx, sy, sz):
    """Distance between segments PQ and RS (m), exact, degenerate segments included.

    ``min_{u,v in [0,1]} |P + u d1 - R - v d2|`` with ``d1 = Q - P``, ``d2 = S - R``: the
    unconstrained minimiser of the quadratic clamped to the square edge by edge (the
    minimum of a convex quadratic over a square lies where clamping ``u``, re-solving
    ``v`` and clamping again lands).  ``a e - b^2 = |d1 x d2|^2`` and
    ``b f - c e = (d1 x d2).(d2 x w)`` (Lagrange's identity) avoid the cancellation of the
    textbook formula, so nearly parallel segments stay exact; parallel ones start from
    ``u = 0``; zero-length segments are points.
    """
    d1x, d1y, d1z = qx - px, qy - py, qz - pz
    d2x, d2y, d2z = sx - rx, sy - ry, sz - rz
    wx, wy, wz = px - rx, py - ry, pz - rz
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * wx + d2y * wy + d2z * wz
    u, v = 0.0, 0.0
    if a <= POINT_EPS2:
        if e > POINT_EPS2:
            v = _clamp01(f / e)
    else:
        c = d1x * wx + d1y * wy + d1z * wz
        if e <= POINT_EPS2:
            u = _clamp01(-c / a)
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            nx, ny, nz = d1y * d2z - d1z * d2y, d1z * d2x - d1x * d2z, d1x * d2y - d1y * d2x
            denom = nx * nx + ny * ny + nz * nz
            if denom > PARALLEL_EPS * a * e:
                mx, my, mz = d2y * wz - d2z * wy, d2z * wx - d2x * wz, d2x * wy - d2y * wx
                u = _clamp01((nx * mx + ny * my + nz * mz) / denom)
            v = (b * u + f) / e
            if v < 0.0:
                v = 0.0
                u = _clamp01(-c / a)
            elif v > 1.0:
                v = 1.0
                u = _clamp01((b - c) / a)
    dx = wx + u * d1x - v * d2x
    dy = wy + u * d1y - v * d2y
    dz = wz + u * d1z - v * d2z
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True)
def self_clearance(A, B, seg_radius, pairs):
    """Signed clearance of capsule pairs ``pairs`` ``(P, 2)`` of the same arm (m), ``(S, N, P)``."""
    S, N = A.shape[0], A.shape[1]
    P = pairs.shape[0]
    out = np.empty((S, N, P))
    for s in range(S):
        for n in range(N):
            for k in range(P):
                i, j = pairs[k, 0], pairs[k, 1]
                d = segment_distance(
                    A[s, n, i, 0],
                    A[s, n, i, 1],
                    A[s, n, i, 2],
                    B[s, n, i, 0],
                    B[s, n, i, 1],
                    B[s, n, i, 2],
                    A[s, n, j, 0],
                    A[s, n, j, 1],
                    A[s, n, j, 2],
                    B[s, n, j, 0],
                    B[s, n, j, 1],
                    B[s, n, j, 2],
                )
                out[s, n, k] = d - seg_radius[i] - seg_radius[j]
    return out


@numba.njit(cache=True)
def pair_clearance(A, B, seg_radius, centers, sphere_radius):
    """Signed clearance of every segment-sphere pair (m), shape ``(S, N, C, J)``.

    ``clearance = dist(c_j, [a_i, b_i]) - r_i - R_j``: the distance between the
    capsule of radius ``r_i`` around segment i and sphere j, negative when they
    overlap (a penetration depth).
    """
    S, N, C = A.shape[0], A.shape[1], A.shape[2]
    J = centers.shape[1]
    out = np.empty((S, N, C, J))
    for s in range(S):
        for n in range(N):
            for c in range(C):
                ax, ay, az = A[s, n, c, 0], A[s, n, c, 1], A[s, n, c, 2]
                bx, by, bz = B[s, n, c, 0], B[s, n, c, 1], B[s, n, c, 2]
                for j in range(J):
                    d = closest_offset(
                        ax, ay, az, bx, by, bz, centers[s, j, 0], centers[s, j, 1], centers[s, j, 2]
                    )
                    out[s, n, c, j] = d - seg_radius[c] - sphere_radius[j]
    return out


@numba.njit(cache=True)
def perpendicular_distance(A, B, centers):
    """The paper's perpendicular distance and foot-of-perpendicular test.

    For segment AB of length L and sphere centre C (the paper's Fig. 2-4):
    ``d = |AB x AC| / |AB|`` (distance from C to the *line* AB),
    ``L1 = sqrt(AC^2 - d^2)``, ``L2 = sqrt(BC^2 - d^2)``, and the foot of the
    perpendicular lies on the segment when ``L1 + L2 == L`` (tested to a
    relative tolerance of FOOT_TOLERANCE).  Returns ``(d, on_segment)``, each
    ``(S, N, C, J)``.  A degenerate segment (a point) gives ``d = |AC|`` and
    ``on_segment = True``.
    """
    S, N, C = A.shape[0], A.shape[1], A.shape[2]
    J = centers.shape[1]
    dist = np.empty((S, N, C, J))
    on = np.empty((S, N, C, J), dtype=np.bool_)
    for s in range(S):
        for n in range(N):
            for c in range(C):
                abx = B[s, n, c, 0] - A[s, n, c, 0]
                aby = B[s, n, c, 1] - A[s, n, c, 1]
                abz = B[s, n, c, 2] - A[s, n, c, 2]
                length = np.sqrt(abx * abx + aby * aby + abz * abz)
                for j in range(J):
                    acx = centers[s, j, 0] - A[s, n, c, 0]
                    acy = centers[s, j, 1] - A[s, n, c, 1]
                    acz = centers[s, j, 2] - A[s, n, c, 2]
                    ac2 = acx * acx + acy * acy + acz * acz
                    if length == 0.0:
                        dist[s, n, c, j] = np.sqrt(ac2)
                        on[s, n, c, j] = True
                        continue
                    # |AB x AC| / |AB|
                    crx = aby * acz - abz * acy
                    cry = abz * acx - abx * acz
                    crz = abx * acy - aby * acx
                    d = np.sqrt(crx * crx + cry * cry + crz * crz) / length
                    bcx, bcy, bcz = acx - abx, acy - aby, acz - abz
                    bc2 = bcx * bcx + bcy * bcy + bcz * bcz
                    l1 = np.sqrt(max(ac2 - d * d, 0.0))
                    l2 = np.sqrt(max(bc2 - d * d, 0.0))
                    dist[s, n, c, j] = d
                    on[s, n, c, j] = abs(l1 + l2 - length) <= FOOT_TOLERANCE * length
    return dist, on


def obstacle_centers(centers0: np.ndarray, velocities: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Sphere centres at each time, ``c_j(t) = c_j + t v_j`` (the paper's model), ``(S, J, 3)``."""
    times = np.asarray(times, dtype=float).reshape(-1, 1, 1)
    return centers0[None, :, :] + times * velocities[None, :, :]
