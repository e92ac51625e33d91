"""Exact signed clearance between a capsule and a box, compiled with numba.

Everything is in the box frame: the box is ``|x_i| <= h_i`` (half extents ``h``, m), the
link's segment is ``p(u) = a + u d``, ``u in [0, 1]`` (``a = rot^T (A - center)``,
``d = rot^T (B - A)``), its radius ``r``.

Separated (the segment misses the box): the clearance is ``min_u |e(p(u))| - r`` with the
excess ``e(p)_i = p_i - clamp(p_i, -h_i, h_i)``.  ``g(u) = |e(p(u))|^2`` is convex,
continuously differentiable and piecewise quadratic, its slope ``g'(u) = 2 d . e(p(u))``
continuous, nondecreasing and piecewise linear with breaks where ``p(u)`` crosses a slab
plane ``x_i = +-h_i``.  The minimiser is the root of ``g'`` (or an end when ``g'`` has one
sign): the breaks bracket it, and on the bracketing piece ``g'`` is linear, so linear
interpolation of ``g'`` between the piece's ends is the exact root (to rounding).

Penetrating (the segment meets the box): the penetration depth of a segment and a box is
the distance from the origin to the boundary of their Minkowski difference, a zonotope with
generators ``e_x, e_y, e_z, d``, whose facet normals are the cross products of generator
pairs: the box's face normals ``e_i`` and ``e_i x d``.  For a unit direction ``n`` the
overlap (the translation along ``n`` that separates the two) is
``min(w - min(n.a, n.b), w + max(n.a, n.b))`` with the box's half width
``w = sum_i h_i |n_i|``; the depth is the least overlap over the facet normals
(separating-axis theorem; any other direction overlaps at least as much).  ``e_i x d`` is
formed exactly in the box frame (``e_x x d = (0, -d_z, d_y)``); it is skipped only when
``|e_i x d|^2 <= PARALLEL_EPS2 |d|^2`` (the facet has vanished to rounding).  The capsule's
penetration depth is the segment's plus ``r`` (the Minkowski difference grows by a ball of
radius ``r``), so the clearance is ``-depth - r``; at touching both branches give ``-r``.
Which branch applies is decided by the separating-axis test whenever the computed gap is
at most ``CONTACT_CHECK``: the gap of a segment through the box is 0 only up to rounding.
"""

from __future__ import annotations

import numba
import numpy as np

#: Gaps (m) at or below this are checked by the separating-axis test: a segment through a
#: box can show a gap of a few ulps where it crosses a face (a flat box: always).
CONTACT_CHECK = 1e-9
#: Cross axes ``e_i x d`` with ``sin^2`` of the angle of ``d`` to ``e_i`` at or below this
#: are skipped in the separating-axis test (their facet has vanished to rounding).
PARALLEL_EPS2 = 1e-30


@numba.njit(cache=True, inline="always")
def to_local(p: tuple, center: tuple, rot: tuple) -> tuple:
    """``rot^T (p - center)``: the world point ``p`` in the obstacle's frame (m), with
    ``rot`` the 9 entries of the rotation matrix row by row."""
    x, y, z = p[0] - center[0], p[1] - center[1], p[2] - center[2]
    return (
        rot[0] * x + rot[3] * y + rot[6] * z,
        rot[1] * x + rot[4] * y + rot[7] * z,
        rot[2] * x + rot[5] * y + rot[8] * z,
    )


@numba.njit(cache=True, inline="always")
def excess(x: float, h: float) -> float:
    """``x - clamp(x, -h, h)``: how far (m, signed) ``x`` lies beyond the slab ``|x| <= h``."""
    if x > h:
        return x - h
    if x < -h:
        return x + h
    return 0.0


@numba.njit(cache=True, inline="always")
def _slope(a: tuple, d: tuple, h: tuple, u: float) -> float:
    """``g'(u) / 2 = d . e(a + u d)`` (m^2) for the box of half extents ``h``."""
    s = 0.0
    for i in range(3):
        s += d[i] * excess(a[i] + u * d[i], h[i])
    return s


@numba.njit(cache=True, inline="always")
def _box_gap(a: tuple, d: tuple, h: tuple, u: float) -> float:
    """``|e(a + u d)|``: the distance (m) from the segment point at ``u`` to the box."""
    s = 0.0
    for i in range(3):
        e = excess(a[i] + u * d[i], h[i])
        s += e * e
    return np.sqrt(s)


@numba.njit(cache=True)
def segment_box_distance(a: tuple, d: tuple, h: tuple) -> float:
    """``min_{u in [0, 1]} |e(a + u d)|`` (m): the distance from the segment to the box,
    exact to rounding, 0 when they meet (the module docstring gives the method)."""
    slo = _slope(a, d, h, 0.0)
    if slo >= 0.0:
        return _box_gap(a, d, h, 0.0)
    shi = _slope(a, d, h, 1.0)
    if shi <= 0.0:
        return _box_gap(a, d, h, 1.0)
    lo, hi = 0.0, 1.0  # g'(lo) <= 0 < g'(hi), no break inside once every break is seen
    for i in range(3):
        if d[i] == 0.0:
            continue
        for side in (-1.0, 1.0):
            t = (side * h[i] - a[i]) / d[i]
            if lo < t < hi:
                s = _slope(a, d, h, t)
                if s <= 0.0:
                    lo, slo = t, s
                else:
                    hi, shi = t, s
    u = lo + (hi - lo) * (-slo / (shi - slo))
    return _box_gap(a, d, h, u)


@numba.njit(cache=True, inline="always")
def _overlap(n0: float, n1: float, n2: float, a: tuple, b: tuple, h: tuple) -> float:
    """The overlap (m, per unit ``|n|``) of the box and the segment ``a``-``b`` along ``n``:
    the shortest push of the segment along ``+-n`` that separates their projections."""
    w = h[0] * abs(n0) + h[1] * abs(n1) + h[2] * abs(n2)
    sa = n0 * a[0] + n1 * a[1] + n2 * a[2]
    sb = n0 * b[0] + n1 * b[1] + n2 * b[2]
    return min(w - min(sa, sb), w + max(sa, sb))


@numba.njit(cache=True)
def segment_box_depth(a: tuple, b: tuple, h: tuple) -> float:
    """The penetration depth (m) of the segment ``a``-``b`` into the box: the least overlap
    over the face normals ``e_i`` and the cross axes ``e_i x d`` (module docstring)."""
    depth = np.inf
    for i in range(3):
        depth = min(depth, h[i] - min(a[i], b[i]), h[i] + max(a[i], b[i]))
    dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    tiny = PARALLEL_EPS2 * (dx * dx + dy * dy + dz * dz)
    n2 = dy * dy + dz * dz  # e_x x d = (0, -dz, dy)
    if n2 > tiny:
        depth = min(depth, _overlap(0.0, -dz, dy, a, b, h) / np.sqrt(n2))
    n2 = dx * dx + dz * dz  # e_y x d = (dz, 0, -dx)
    if n2 > tiny:
        depth = min(depth, _overlap(dz, 0.0, -dx, a, b, h) / np.sqrt(n2))
    n2 = dx * dx + dy * dy  # e_z x d = (-dy, dx, 0)
    if n2 > tiny:
        depth = min(depth, _overlap(-dy, dx, 0.0, a, b, h) / np.sqrt(n2))
    return depth


@numba.njit(cache=True, inline="always")
def capsule_box_clearance(
    A: tuple, B: tuple, r: float, center: tuple, rot: tuple, h: tuple
) -> float:
    """Signed clearance (m) of the capsule ``A``-``B`` (radius ``r``) and the box centred at
    ``center``, axes ``rot`` (9 entries row by row), half extents ``h``: ``distance - r``
    when the segment misses the box, ``-depth - r`` when it meets it (exact to rounding)."""
    a = to_local(A, center, rot)
    b = to_local(B, center, rot)
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    gap = segment_box_distance(a, d, h)
    if gap > CONTACT_CHECK:
        return gap - r
    depth = segment_box_depth(a, b, h)  # positive iff no axis separates them
    return -depth - r if depth > 0.0 else gap - r
