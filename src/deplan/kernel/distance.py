"""Compiled signed clearances of capsules: capsule-obstacle, capsule-capsule, and their minimum.

A capsule is every point within ``r`` of a segment ``AB``.  Signed clearances (m;
negative values are penetration depths, as Coal's signed distances):

    capsule c - sphere j:   d(x_j, A_c B_c) - r_c - R_j,   d(x, AB) = min_u |A + u (B - A) - x|
    capsule c - obstacle j: :func:`deplan.kernel.shape_distance.capsule_obstacle_clearance`
                            (box, capsule, cylinder, plane; signed as Coal's)
    capsule i - capsule k:  d(A_i B_i, A_k B_k) - r_i - r_k,
                            d(PQ, RS) = min_{u, v in [0, 1]} |P + u (Q - P) - R - v (S - R)|

with ``u, v`` clamped to the segments.  A sphere keeps its own expression
(:func:`point_segment_distance`), so that plans among spheres stay bit for bit what they
were.  The segment-segment minimiser is Ericson's
(Real-Time Collision Detection, 5.1.9) with the cancellation-free line parameter
``u = (d1 x d2).(d2 x w) / |d1 x d2|^2`` (``d1 = Q - P``, ``d2 = S - R``, ``w = P - R``),
so nearly parallel segments stay exact (:func:`deplan.geometry.segment_distance`, the one
copy of it).  Segments shorter than ``sqrt(POINT_EPS2)`` are points.

Obstacles are a shape table (:mod:`deplan.kernel.obstacles`, passed to the kernels as the
tuple ``ShapeTable.args``: ``kinds (J,)``, ``rots (J, 3, 3)``, ``dims (J, 3)``, ``mode (C,
J)``, ``radius (J,)``, ``plain``, ``clouds`` (the point clouds' trees,
:mod:`deplan.kernel.points_distance`)): a pair of mode 0 is not checked (``+inf``), mode 1 is
the capsule, modes 2 and 3 the ball of its radius at its end A or B.  A table of spheres
checked whole (``plain``) takes the loop of spheres alone, as fast as before shapes.

Row layout: for ``Q (S, N, nq)`` flattened to rows, row ``n`` sees the obstacle centres
``centers[n // N]`` (the obstacles at the time of its sample).  Rows are evaluated by
``*_rows`` kernels, serial or in parallel chunks as in :mod:`deplan.kernel.fk`.

Compilation: numba keys its cache on each file alone; after editing
``shape_distance.py`` (or what it compiles in) delete ``deplan/kernel/__pycache__``.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.geometry import POINT_EPS2, segment_distance
from deplan.kernel.fk import fk_one, segments_one
from deplan.kernel.points_distance import STACK, cloud_clearance
from deplan.kernel.shape_distance import POINTS, SPHERE, shape_clearance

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


@numba.njit(cache=True, inline="always")
def pair_clearance(
    A: np.ndarray,
    B: np.ndarray,
    c: int,
    r: float,
    j: int,
    mode: int,
    centers: np.ndarray,
    kinds: np.ndarray,
    rots: np.ndarray,
    dims: np.ndarray,
    clouds: tuple,
    stack: np.ndarray,
    bound: float,
    probe: bool = False,
) -> float:
    """Signed clearance (m) of capsule ``c`` (``A[c]``-``B[c]``, radius ``r``) and obstacle
    ``j`` centred at ``centers[j]``, pair ``mode`` 1 (the capsule), 2 or 3 (the ball of
    radius ``r`` at end A or B): ``d(x_j, A_c B_c) - r - R_j`` for a sphere of mode 1 (the
    expression planning among spheres has always used), a cloud's
    :func:`~deplan.kernel.points_distance.cloud_clearance` (exact below ``bound``, m; or its
    cheap upper bound, ``probe``), else :func:`shape_clearance`."""
    kind = kinds[j]
    if kind == SPHERE and mode == 1:
        return point_segment_distance(A[c], B[c], centers[j]) - r - dims[j, 0]
    a = (A[c, 0], A[c, 1], A[c, 2])
    b = (B[c, 0], B[c, 1], B[c, 2])
    if mode == 2:
        b = a
    elif mode == 3:
        a = b
    x = (centers[j, 0], centers[j, 1], centers[j, 2])
    m = (rots[j, 0, 0], rots[j, 0, 1], rots[j, 0, 2], rots[j, 1, 0], rots[j, 1, 1])
    m = m + (rots[j, 1, 2], rots[j, 2, 0], rots[j, 2, 1], rots[j, 2, 2])
    if kind == POINTS:
        return cloud_clearance(a, b, r, x, m, dims[j, 0], clouds, j, stack, bound, probe)
    return shape_clearance(a, b, r, kind, x, m, (dims[j, 0], dims[j, 1], dims[j, 2]))


@numba.njit(cache=True)
def shapes_table(A, B, cap_radius, x, kinds, rots, dims, mode, clouds, stack, out) -> None:
    """``out[c, j]``: :func:`pair_clearance` of every pair of one configuration (m), ``+inf``
    where the pair is not checked (mode 0); the table's arrays as in :func:`shapes_min`."""
    for c in range(A.shape[0]):
        for j in range(kinds.shape[0]):
            m = mode[c, j]
            if m:
                out[c, j] = pair_clearance(
                    A, B, c, cap_radius[c], j, m, x, kinds, rots, dims, clouds, stack, np.inf
                )
            else:
                out[c, j] = np.inf


@numba.njit(cache=True, nogil=True)
def obstacle_rows(
    lo: int,
    hi: int,
    kin: tuple,
    caps: tuple,
    Q: np.ndarray,
    per_sample: int,
    centers: np.ndarray,
    shapes: tuple,
    out: np.ndarray,
) -> None:
    """``out[n, c, j]``: :func:`pair_clearance` with ``x = centers[n // per_sample]``,
    ``+inf`` where the pair's mode is 0 (not checked); ``shapes`` is
    :attr:`deplan.kernel.obstacles.ShapeTable.args`."""
    nj, C = kin[0].shape[0], caps[0].shape[0]
    cap_radius = caps[3]
    kinds, rots, dims, mode, radius, plain, clouds = shapes
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    stack = np.empty(STACK, np.int64)
    for n in range(lo, hi):
        s = n // per_sample
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A, B)
        x = centers[s]
        if not plain:
            shapes_table(A, B, cap_radius, x, kinds, rots, dims, mode, clouds, stack, out[n])
            continue
        for c in range(C):
            for j in range(radius.shape[0]):
                d = point_segment_distance(A[c], B[c], x[j])
                out[n, c, j] = d - cap_radius[c] - radius[j]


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
def sphere_min(
    A: np.ndarray,
    B: np.ndarray,
    cap_radius: np.ndarray,
    centers: np.ndarray,
    sphere_radius: np.ndarray,
    pairs: np.ndarray,
    half: np.ndarray,
) -> float:
    """The smallest clearance (m) of one configuration's capsules ``A``-``B`` over every
    sphere ``centers (J, 3)`` of radius ``sphere_radius`` and every self pair; ``half`` is
    scratch ``(C,)``: a plain table (spheres checked whole), as before other shapes."""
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


@numba.njit(cache=True)
def shapes_min(
    A: np.ndarray,
    B: np.ndarray,
    cap_radius: np.ndarray,
    centers: np.ndarray,
    kinds: np.ndarray,
    rots: np.ndarray,
    dims: np.ndarray,
    mode: np.ndarray,
    clouds: tuple,
    pairs: np.ndarray,
    half: np.ndarray,
    stack: np.ndarray,
) -> float:
    """:func:`sphere_min` of any table (:func:`pair_clearance` of every checked pair, the
    table's arrays of :attr:`~deplan.kernel.obstacles.ShapeTable.args`).  Point clouds go
    last: every other pair and the self pairs first, then each cloud pair's cheap upper
    bound (a probe), then each cloud pair searched only below the smallest clearance so
    far -- which keeps the minimum exact, and skips the capsules a cloud cannot be nearest
    to.  Not inlined:
    callers branch on ``plain`` between the two, and an array argument used past a branch
    of an inlined function costs reference counts on every call."""
    best = np.inf
    has_clouds = False
    for c in range(A.shape[0]):
        for j in range(kinds.shape[0]):
            m = mode[c, j]
            if m and kinds[j] == POINTS:
                has_clouds = True
            elif m:
                d = pair_clearance(
                    A, B, c, cap_radius[c], j, m, centers, kinds, rots, dims, clouds, stack, best
                )
                if d < best:
                    best = d
    if pairs.shape[0]:
        _half_lengths(A, B, half)
        best = _self_min(A, B, cap_radius, pairs, half, best)
    if not has_clouds:
        return best
    for probe in (True, False):
        for c in range(A.shape[0]):
            for j in range(kinds.shape[0]):
                m = mode[c, j]
                if m and kinds[j] == POINTS:
                    d = pair_clearance(
                        A, B, c, cap_radius[c], j, m, centers, kinds, rots, dims, clouds, stack,
                        best, probe,
                    )  # fmt: skip
                    if d < best:
                        best = d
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
    shapes: tuple,
    pairs: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out[n]``: the smallest clearance over every checked capsule-obstacle pair and
    every self pair (m), ``+inf`` when there is none.

    The same per-pair expressions as :func:`obstacle_rows` and :func:`self_rows`, so the
    result equals the minimum of their arrays bit for bit.  Obstacle pairs go first, so
    that the self-pair cull of :func:`_self_min` starts from a low ``best``.
    """
    nj, C = kin[0].shape[0], caps[0].shape[0]
    cap_radius = caps[3]
    kinds, rots, dims, mode, radius, plain, clouds = shapes
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    half = np.empty(C)
    stack = np.empty(STACK, np.int64)
    for n in range(lo, hi):
        s = n // per_sample
        fk_one(kin, Q[n], nj - 1, R, p, L, E)
        segments_one(R, p, caps, A, B)
        x = centers[s]
        if plain:
            out[n] = sphere_min(A, B, cap_radius, x, radius, pairs, half)
        else:
            out[n] = shapes_min(
                A, B, cap_radius, x, kinds, rots, dims, mode, clouds, pairs, half, stack
            )
