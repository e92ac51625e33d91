"""Signed clearances between a link capsule and obstacles of every shape, compiled with numba:
the kernels' dispatch on the shape codes of :mod:`deplan.shape_kinds.registry`.

A link is a capsule: every point within ``r`` of the segment ``A``-``B`` (world, m).  An
obstacle ``j`` is ``(kind, center, rot, dims)``: a shape code below, the world position of
its centre (for a plane: a point on it), its world-from-local rotation ``rot (3, 3)``
(columns are the local axes in world coordinates) and ``dims (3,)`` (m):

    SPHERE    (R, 0, 0)
    BOX       (hx, hy, hz): half extents along local x, y, z
    CAPSULE   (radius, half_length, 0): the segment center +- half_length z_local
    CYLINDER  (radius, half_length, 0): axis along local z, flat caps
    PLANE     (0, 0, 0): the solid half-space n . (x - center) <= 0, n = rot[:, 2]
    POINTS    (R, 0, 0): balls of radius R about its points (a table of variable size,
              :class:`~deplan.kernel.points_distance.PointClouds`)

The signed clearance follows Coal: the separation distance when positive, minus the
penetration depth (the length of the shortest translation that separates the solids)
when negative.  Per shape, with ``d(x, AB)`` the point-segment and ``d(AB, PQ)`` the
segment-segment distance of :mod:`deplan.kernel.distance` / :mod:`deplan.geometry`:

    sphere    d(center, AB) - r - R                                    exact
    capsule   d(AB, PQ) - r - radius                                   exact
    plane     min(n . (A - center), n . (B - center)) - r              exact
    box       :mod:`deplan.kernel.box_distance`                        exact
    cylinder  :mod:`deplan.kernel.cylinder_distance`                   root searches
                                                                       converged to rounding
    points    min_k d(p_k, AB) - r - R, culled by a tree               exact
              (:mod:`deplan.kernel.points_distance`)

(the penetrating branches too: a capsule's depth is its segment's plus ``r``).  Being a
signed distance between the two solids, the clearance changes by at most ``|delta|``
when the obstacle is translated by ``delta``, and by at most ``max(|dA|, |dB|)`` when the
segment's ends move by ``dA``, ``dB``.  Unknown shape codes give NaN.  The codes are
those of :mod:`deplan.world.shapes` (this package imports nothing from ``deplan.world``).

Compilation: numba caches each function keyed on its own file only; after editing
``box_distance.py``, ``cylinder_distance.py`` or ``ellipse.py`` delete
``deplan/kernel/__pycache__``, as this module compiles their functions into its own.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.geometry import segment_distance
from deplan.kernel.box_distance import capsule_box_clearance
from deplan.kernel.cylinder_distance import capsule_cylinder_clearance
from deplan.kernel.points_distance import STACK, PointClouds, cloud_clearance
from deplan.shape_kinds.registry import (
    BOX,
    CAPSULE,
    CYLINDER,
    FIXED_SIZE,
    PLANE,
    POINTS,
    SHAPE_CODES,
    SPHERE,
)

#: The codes of the shapes whose ``dims`` row is the whole shape, in order.
SHAPES = FIXED_SIZE
#: Every shape code: those and the point cloud.
ALL_SHAPES = tuple(SHAPE_CODES.values())


@numba.njit(cache=True, inline="always")
def capsule_sphere_clearance(A: tuple, B: tuple, r: float, center: tuple, R: float) -> float:
    """``d(center, AB) - r - R`` (m): the segment distance to the zero-length segment at
    ``center`` (the same arithmetic as :func:`deplan.kernel.distance.point_segment_distance`)."""
    cx, cy, cz = center
    gap = segment_distance(A[0], A[1], A[2], B[0], B[1], B[2], cx, cy, cz, cx, cy, cz)
    return gap - r - R


@numba.njit(cache=True, inline="always")
def capsule_capsule_clearance(
    A: tuple, B: tuple, r: float, center: tuple, rot: tuple, radius: float, half: float
) -> float:
    """``d(AB, PQ) - r - radius`` (m), ``P, Q = center -+ half z_local``, ``z_local`` the
    last column of ``rot`` (9 entries row by row)."""
    zx, zy, zz = half * rot[2], half * rot[5], half * rot[8]
    cx, cy, cz = center
    gap = segment_distance(
        A[0], A[1], A[2], B[0], B[1], B[2], cx - zx, cy - zy, cz - zz, cx + zx, cy + zy, cz + zz
    )
    return gap - r - radius


@numba.njit(cache=True, inline="always")
def capsule_plane_clearance(A: tuple, B: tuple, r: float, center: tuple, rot: tuple) -> float:
    """``min(n . (A - center), n . (B - center)) - r`` (m), ``n`` the last column of
    ``rot``: the deeper end's signed height over the plane; exact in penetration too (the
    shortest separating push is along ``n``)."""
    nx, ny, nz = rot[2], rot[5], rot[8]
    ha = nx * (A[0] - center[0]) + ny * (A[1] - center[1]) + nz * (A[2] - center[2])
    hb = nx * (B[0] - center[0]) + ny * (B[1] - center[1]) + nz * (B[2] - center[2])
    return min(ha, hb) - r


@numba.njit(cache=True, inline="always")
def capsule_obstacle_clearance(
    A: np.ndarray,
    B: np.ndarray,
    r: float,
    kind: int,
    center: np.ndarray,
    rot: np.ndarray,
    dims: np.ndarray,
) -> float:
    """The signed clearance (m) between the capsule ``A``-``B`` (``(3,)`` world, m) of
    radius ``r`` and the obstacle ``(kind, center (3,), rot (3, 3), dims (3,))``:
    positive the separation, negative minus the penetration depth (module docstring).

    The arrays are read into scalars first: arrays used past the shape branches cost
    numba two atomic reference counts each per call (measured: 90 ns instead of 5 ns).
    """
    a = (A[0], A[1], A[2])
    b = (B[0], B[1], B[2])
    c = (center[0], center[1], center[2])
    m = (rot[0, 0], rot[0, 1], rot[0, 2], rot[1, 0], rot[1, 1], rot[1, 2])
    m = m + (rot[2, 0], rot[2, 1], rot[2, 2])
    h = (dims[0], dims[1], dims[2])
    return shape_clearance(a, b, r, kind, c, m, h)


@numba.njit(cache=True)
def shape_clearance(a: tuple, b: tuple, r: float, kind: int, c: tuple, m: tuple, h: tuple) -> float:
    """:func:`capsule_obstacle_clearance` of scalars: the
    capsule ``a``-``b`` (3-tuples, m) of radius ``r`` and the obstacle of shape ``kind``,
    centre ``c``, rotation ``m`` (9 entries row by row) and dimensions ``h`` -- the same
    per-shape functions.  Not inlined and free of arrays, so that the loops calling it
    take no reference counts (an array argument past a shape branch costs two atomic
    ones per call)."""
    if kind == SPHERE:
        return capsule_sphere_clearance(a, b, r, c, h[0])
    if kind == BOX:
        return capsule_box_clearance(a, b, r, c, m, h)
    if kind == CAPSULE:
        return capsule_capsule_clearance(a, b, r, c, m, h[0], h[1])
    if kind == CYLINDER:
        return capsule_cylinder_clearance(a, b, r, c, m, h)
    if kind == PLANE:
        return capsule_plane_clearance(a, b, r, c, m)
    return np.nan


@numba.njit(cache=True)
def clearance_table(
    A: np.ndarray,
    B: np.ndarray,
    r: np.ndarray,
    kinds: np.ndarray,
    centers: np.ndarray,
    rots: np.ndarray,
    dims: np.ndarray,
    cloud: tuple,
    out: np.ndarray,
) -> None:
    """``out[c, j]``: :func:`capsule_obstacle_clearance` of capsule ``c`` and obstacle
    ``j`` (m), for ``A, B (C, 3)``, ``r (C,)``, ``kinds (J,)``, ``centers (J, 3)``,
    ``rots (J, 3, 3)``, ``dims (J, 3)``, ``out (C, J)``; a cloud's from ``cloud``
    (:attr:`~deplan.kernel.points_distance.PointClouds.args`)."""
    stack = np.empty(STACK, np.int64)
    for c in range(A.shape[0]):
        for j in range(kinds.shape[0]):
            if kinds[j] == POINTS:
                a = (A[c, 0], A[c, 1], A[c, 2])
                b = (B[c, 0], B[c, 1], B[c, 2])
                x = (centers[j, 0], centers[j, 1], centers[j, 2])
                m = (rots[j, 0, 0], rots[j, 0, 1], rots[j, 0, 2], rots[j, 1, 0], rots[j, 1, 1])
                m = m + (rots[j, 1, 2], rots[j, 2, 0], rots[j, 2, 1], rots[j, 2, 2])
                out[c, j] = cloud_clearance(a, b, r[c], x, m, dims[j, 0], cloud, j, stack, np.inf)
                continue
            out[c, j] = capsule_obstacle_clearance(
                A[c], B[c], r[c], kinds[j], centers[j], rots[j], dims[j]
            )


def clearances(
    A: np.ndarray,
    B: np.ndarray,
    r: np.ndarray,
    kinds: np.ndarray,
    centers: np.ndarray,
    rots: np.ndarray,
    dims: np.ndarray,
    clouds: PointClouds | None = None,
) -> np.ndarray:
    """Signed clearances (m) of every capsule and obstacle, ``(C, J)``.

    ``A, B (C, 3)`` segment ends (m), ``r (C,)`` radii (m); ``kinds (J,)`` shape codes,
    ``centers (J, 3)`` (m), ``rots (J, 3, 3)``, ``dims (J, 3)`` (m) as in the module
    docstring, and the trees of the clouds among them (``clouds``, needed when there are
    any).  Inputs are converted to contiguous float64 (``kinds`` to int64).
    """
    A = np.ascontiguousarray(A, dtype=np.float64).reshape(-1, 3)
    B = np.ascontiguousarray(B, dtype=np.float64).reshape(-1, 3)
    r = np.ascontiguousarray(r, dtype=np.float64).reshape(-1)
    kinds = np.ascontiguousarray(kinds, dtype=np.int64).reshape(-1)
    J = kinds.shape[0]
    centers = np.ascontiguousarray(centers, dtype=np.float64).reshape(J, 3)
    rots = np.ascontiguousarray(rots, dtype=np.float64).reshape(J, 3, 3)
    dims = np.ascontiguousarray(dims, dtype=np.float64).reshape(J, 3)
    if B.shape != A.shape or r.shape != (A.shape[0],):
        raise ValueError(f"A {A.shape}, B {B.shape}, r {r.shape}: expected (C, 3), (C, 3), (C,)")
    if clouds is None:
        if np.any(kinds == POINTS):
            raise ValueError("kinds holds a point cloud: pass its PointClouds as clouds")
        clouds = PointClouds.empty(J)
    out = np.empty((A.shape[0], J))
    clearance_table(A, B, r, kinds, centers, rots, dims, clouds.args, out)
    return out
