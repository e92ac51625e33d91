"""Compiled signed clearances of capsules: capsule-sphere, capsule-capsule, and their minimum.

A capsule is every point within ``r`` of a segment ``AB``; a sphere (centre ``x``,
radius ``R``) is a capsule of zero length.  Signed clearances (m; negative values are
penetration depths, as Coal's signed distances):

    capsule c - sphere j:   d(x_j, A_c B_c) - r_c - R_j,   d(x, AB) = min_u |A + u (B - A) - x|
    capsule i - capsule k:  d(A_i B_i, A_k B_k) - r_i - r_k,
                            d(PQ, RS) = min_{u, v in [0, 1]} |P + u (Q - P) - R - v (S - R)|

with ``u, v`` clamped to the segments.  The segment-segment minimiser is Ericson's
(Real-Time Collision Detection, 5.1.9) with the cancellation-free line parameter
``u = (d1 x d2).(d2 x w) / |d1 x d2|^2`` (``d1 = Q - P``, ``d2 = S - R``, ``w = P - R``),
so nearly parallel segments stay exact (:func:`deplan.geometry.segment_distance`, the one
copy of it).  Segments shorter than ``sqrt(POINT_EPS2)`` are points.

Row layout: for ``Q (S, N, nq)`` flattened to rows, row ``n`` sees the sphere centres
``centers[n // N]`` (the obstacles at the time of its sample).  Rows are evaluated by
``*_rows`` kernels, serial or in parallel chunks as in :mod:`deplan.kernel.fk`.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.geometry import POINT_EPS2, segment_distance
from deplan.kernel.fk import fk_one, segments_one

#: Slack (m) of the self-pair culling bound in :func:`min_rows`, far above rounding.
CULL_MARGIN = 1e-9


@numba.njit(cache=True, inline="always")
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@numba.njit(cache=True, inline="always")
def point_segment_distance(A: np.ndarray, B: np.ndarray, c: np.ndarray) -> float:
    """``min_u |A + u (B - A) - c|``, u in [0, 1] (m); a zero-length AB is the point A."""
    abx, aby, abz = B[0] - A[0], B[1] - A[1], B[2] - A[2]
    acx, acy, acz = c[0] - A[0], c[1] - A[1], c[2] - A[2]
    ab2 = abx * abx + aby * aby + abz * abz
    u = _clamp01((acx * abx + acy * aby + acz * abz) / ab2) if ab2 > POINT_EPS2 else 0.0
    dx, dy, dz = acx - u * abx, acy - u * aby, acz - u * abz
    return np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True, inline="always")
def segment_segment_distance(P: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray) -> float:
    """``min_{u,v in [0,1]} |P + u d1 - R - v d2|``, ``d1 = Q - P``, ``d2 = S - R`` (m):
    :func:`deplan.geometry.segment_distance` of the points."""
    return segment_distance(P[0], P[1], P[2], Q[0], Q[1], Q[2], R[0], R[1], R[2], S[0], S[1], S[2])


@numba.njit(cache=True, nogil=True)
def sphere_rows(lo: int, hi: int, kin: tuple, caps: tuple, Q: np.ndarray,  # fmt: skip
                per_sample: int, centers: np.ndarray, sphere_radius: np.ndarray,
                out: np.ndarray) -> None:
    """``out[n, c, j] = d(x_j, A_c B_c) - r_c - R_j`` with ``x = centers[n // per_sample]``."""
    nj, C, J = kin[0].shape[0], caps[0].shape[0], sphere_radius.shape[0]
    cap_radius = caps[3]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    for n in range(lo, hi):
        s = n // per_sample
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A, B)
        for c in range(C):
            for j in range(J):
                d = point_segment_distance(A[c], B[c], centers[s, j])
                out[n, c, j] = d - cap_radius[c] - sphere_radius[j]



@numba.njit(cache=True, nogil=True)
def self_rows(
    lo: int, hi: int, kin: tuple, caps: tuple, Q: np.ndarray, pairs: np.ndarray, out: np.ndarray
) -> None:
    """``out[n, k] = d(A_i B_i, A_l B_l) - r_i - r_l`` for ``(i, l) = pairs[k]``."""
    nj, C = kin[0].shape[0], caps[0].shape[0]
    cap_radius = caps[3]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    for n in range(lo, hi):
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A, B)
        for k in range(pairs.shape[0]):
            i, m = pairs[k, 0], pairs[k, 1]
            d = segment_segment_distance(A[i], B[i], A[m], B[m])
            out[n, k] = d - cap_radius[i] - cap_radius[m]



@numba.njit(cache=True, inline="always")
def _half_lengths(A: np.ndarray, B: np.ndarray, half: np.ndarray) -> None:
    """``half[c] = |B_c - A_c| / 2`` (m)."""
    for c in range(A.shape[0]):
        dx, dy, dz = B[c, 0] - A[c, 0], B[c, 1] - A[c, 1], B[c, 2] - A[c, 2]
        half[c] = 0.5 * np.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True, inline="always")
def _self_min(
    A: np.ndarray,
    B: np.ndarray,
    cap_radius: np.ndarray,
    pairs: np.ndarray,
    half: np.ndarray,
    best: float,
) -> float:
    """``min(best, clearance of each self pair)``, skipping pairs that provably lose.

    With midpoints ``m`` and half-lengths ``h``, a pair's clearance is at least
    ``|m_i - m_l| - h_i - h_l - r_i - r_l``; a pair whose bound exceeds ``best`` by
    ``CULL_MARGIN`` cannot change the minimum and is not computed.
    """
    for k in range(pairs.shape[0]):
        i, m = pairs[k, 0], pairs[k, 1]
        reach = best + half[i] + half[m] + cap_radius[i] + cap_radius[m] + CULL_MARGIN
        if reach > 0.0:
            dm2 = 0.0
            for r in range(3):
                dr = (A[i, r] + B[i, r]) - (A[m, r] + B[m, r])
                dm2 += dr * dr
            if dm2 >= 4.0 * reach * reach:
                continue
        d = segment_segment_distance(A[i], B[i], A[m], B[m]) - cap_radius[i] - cap_radius[m]
        if d < best:
            best = d
    return best


@numba.njit(cache=True, inline="always")
def config_min(
    A: np.ndarray,
    B: np.ndarray,
    cap_radius: np.ndarray,
    centers: np.ndarray,
    sphere_radius: np.ndarray,
    pairs: np.ndarray,
    half: np.ndarray,
) -> float:
    """The smallest clearance (m) of one configuration's capsules ``A``-``B`` over every
    sphere ``centers (J, 3)`` and self pair; ``half`` is scratch ``(C,)``."""
    best = np.inf
    for c in range(A.shape[0]):
        for j in range(sphere_radius.shape[0]):
            d = point_segment_distance(A[c], B[c], centers[j]) - cap_radius[c] - sphere_radius[j]
            if d < best:
                best = d
    if pairs.shape[0]:
        _half_lengths(A, B, half)
        best = _self_min(A, B, cap_radius, pairs, half, best)
    return best


@numba.njit(cache=True, nogil=True)
def min_rows(
    lo: int,
    hi: int,
    kin: tuple,
    caps: tuple,
    Q: np.ndarray,
    per_sample: int,
    centers: np.ndarray,
    sphere_radius: np.ndarray,
    pairs: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out[n]``: the smallest clearance over every capsule-sphere and self pair (m),
    ``+inf`` when there is none.

    The same per-pair expressions as :func:`sphere_rows` and :func:`self_rows`, so the
    result equals the minimum of their arrays bit for bit.  Sphere pairs go first, so
    that the self-pair cull of :func:`_self_min` starts from a low ``best``.
    """
    nj, C = kin[0].shape[0], caps[0].shape[0]
    cap_radius = caps[3]
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    half = np.empty(C)
    for n in range(lo, hi):
        s = n // per_sample
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A, B)
        out[n] = config_min(A, B, cap_radius, centers[s], sphere_radius, pairs, half)

